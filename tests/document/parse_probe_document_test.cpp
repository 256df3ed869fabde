// parseProbeDocument is the inverse of probeDocument: real results (analyzeImage over several
// option sets: both frames, both orders, windows, normalisation, no error model, double
// precision)
// written, read back and written again give the same JSON, field for field; and what is not
// a probe document is refused.
#include "probe/parse_probe_document.h"

#include <gtest/gtest.h>

#include <cmath>

#include "probe/document.h"
#include "probe/error.h"
#include "probe/probe.h"

namespace {

probe::Image sky(int width, int height) {
    probe::Image img(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            float* t = img.texel(x, y);
            const float up = 1.0f - float(y) / float(height);
            t[0] = 0.1f + 2.0f * up * up;
            t[1] = 0.2f + up + 0.01f * float(x % 7);
            t[2] = 0.3f + 0.5f * std::sin(float(x) * 0.3f);
        }
    return img;
}

TEST(ParseProbeDocument, IsTheInverseOfProbeDocument) {
    const probe::Image image = sky(64, 32);
    std::vector<probe::ProbeOptions> cases(9);
    cases[6].rotateDegrees = -47.5;
    cases[8].precision = probe::SumPrecision::Double;
    cases[7].sun = true;  // this sky has no sun: sun null, the residual is the probe
    cases[1].frame = probe::Frame::Paper;
    cases[2].order = 1;
    cases[3].window = probe::Window::Hann;
    cases[4].window = probe::Window::Dering;
    cases[4].order = 1;
    cases[5].normalize = true;
    cases[5].errorModel = false;
    cases[5].exposureStatistic = probe::ExposureStatistic::P95;
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const probe::ProbeResult r = probe::analyzeImage(image, cases[i]);
        const nlohmann::json doc = probe::probeDocument(r, std::string(64, 'c'));
        const probe::ParsedProbeDocument parsed = probe::parseProbeDocument(doc);
        EXPECT_EQ(parsed.id, std::string(64, 'c'));
        EXPECT_EQ(probe::probeDocument(parsed.result, parsed.id), doc) << "case " << i;
        // Through the text, as the cache holds it.
        const auto again = probe::parseProbeDocument(nlohmann::json::parse(doc.dump()));
        EXPECT_EQ(probe::probeDocument(again.result, again.id), doc) << "case " << i;
        EXPECT_EQ(again.result.matrices.r, r.matrices.r);
        EXPECT_EQ(again.result.exposure.ev, r.exposure.ev);
        EXPECT_EQ(again.result.layout.layout, r.layout.layout);
        EXPECT_EQ(again.result.precision, r.precision);
        // `precision` is said only when it is not the default.
        EXPECT_EQ(doc.contains("precision"), i == 8) << "case " << i;
        if (i == 8) {
            EXPECT_EQ(doc["precision"], "double");
        }
    }
}

TEST(ParseProbeDocument, IsTheInverseOfProbeDocumentWithASun) {
    probe::Image image = sky(64, 32);
    for (int c = 0; c < 3; ++c) image.texel(40, 9)[c] = 2e5f;
    probe::ProbeOptions o;
    o.sun = true;
    o.rotateDegrees = 20;
    const probe::ProbeResult r = probe::analyzeImage(image, o);
    ASSERT_TRUE(r.sun && r.sun->sun) << (r.sun ? r.sun->reason : "");
    const nlohmann::json doc = probe::probeDocument(r, std::string(64, 'c'));
    const auto again = probe::parseProbeDocument(nlohmann::json::parse(doc.dump()));
    EXPECT_EQ(probe::probeDocument(again.result, again.id), doc);
    EXPECT_EQ(again.result.sun->residualMatrices.r, r.sun->residualMatrices.r);
    EXPECT_EQ(again.result.sun->sun->direction, r.sun->sun->direction);
}

TEST(ParseProbeDocument, RefusesWhatIsNotAProbeDocument) {
    const nlohmann::json doc = probe::probeDocument(probe::analyzeImage(sky(16, 8), {}), "id");
    for (const char* drop : {"matrices", "exposure", "layout", "stats"}) {
        nlohmann::json broken = doc;
        broken.erase(drop);
        EXPECT_THROW(probe::parseProbeDocument(broken), probe::Error) << drop;
    }
    nlohmann::json badLayout = doc;
    badLayout["layout"] = "spiral";
    EXPECT_THROW(probe::parseProbeDocument(badLayout), probe::Error);
    nlohmann::json shortMatrix = doc;
    shortMatrix["matrices"]["g"] = nlohmann::json::array({1, 2, 3});
    EXPECT_THROW(probe::parseProbeDocument(shortMatrix), probe::Error);
    EXPECT_THROW(probe::parseProbeDocument(probe::errorDocument("x", "y")), probe::Error);
}

}  // namespace
