// core/sun.h on the synthetic sky + 5e4 sun (support/sky_and_sun.h), whose answers are known:
// the direction within 0.25 degrees, the irradiance within 2%, the residual equal to the sky
// alone within 1e-3 of L00, in both frames and in equirect, angular and cube layouts; no sun
// in a probe without one; sun + residual beats SH alone; the real probes when present.
#include "probe/sun.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>
#include <string>

#include "probe/irradiance.h"
#include "probe/probe.h"
#include "probe/sh_rotation.h"
#include "reference.h"
#include "sky_and_sun.h"

namespace probe {
namespace {

using probe_test::kPi;

struct Case {
    Layout layout;
    int width, height;
};

std::string name(const Case& c) {
    return std::string(layoutName(c.layout)) + " " + std::to_string(c.width) + "x" +
           std::to_string(c.height);
}

class SunOnSyntheticSky : public ::testing::TestWithParam<Case> {
  protected:
    static Image skyAndSun(const Case& c) {
        Image image = probe_test::renderSky(c.layout, c.width, c.height);
        probe_test::addSun(image, c.layout, probe_test::standardSun());
        return image;
    }
};

TEST_P(SunOnSyntheticSky, FindsTheSunAndLeavesTheSky) {
    const Case c = GetParam();
    const Image image = skyAndSun(c);
    const probe_test::SunDisc truth = probe_test::standardSun();
    const glm::dvec3 wantIrradiance = probe_test::sunIrradiance(truth);
    const RadianceSH skyPaper = [] {
        RadianceSH L(2);
        const auto c9 = probe_test::skyCoefficients();
        for (int k = 0; k < 9; ++k) L.L[k] = c9[k];
        return L;
    }();
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        ProbeOptions o;
        o.layout = c.layout;
        o.frame = frame;
        o.sun = true;
        const ProbeResult r = analyzeImage(image, o);
        ASSERT_TRUE(r.sun.has_value());
        ASSERT_TRUE(r.sun->sun.has_value()) << name(c) << ": " << r.sun->reason;
        const Sun& s = *r.sun->sun;
        const glm::dvec3 want = fromPaperFrame(truth.direction, frame);
        const double angleDeg = probe_test::angleBetween(s.direction, want) * 180 / kPi;
        EXPECT_LT(angleDeg, 0.25) << name(c) << " " << frameName(frame);
        for (int ch = 0; ch < 3; ++ch)
            EXPECT_NEAR(s.irradiance[ch], wantIrradiance[ch], 0.02 * wantIrradiance[ch]) << name(c);
        const RadianceSH sky = toFrame(skyPaper, frame);
        double worst = 0.0;
        for (int k = 0; k < 9; ++k)
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst,
                                 std::abs(r.sun->residual.L[k][ch] - sky.L[k][ch]) / sky.L[0][ch]);
        EXPECT_LT(worst, 1e-3) << name(c) << " " << frameName(frame);
        // The full probe holds the sun: its L00 is far from the sky's.
        EXPECT_GT(std::abs(r.radiance.L[0].x - sky.L[0].x) / sky.L[0].x, 0.5);
        EXPECT_LT(r.sun->errors.sunPlusResidual.max, r.sun->errors.shOnly.max) << name(c);
        EXPECT_LT(r.sun->errors.sunPlusResidual.mean, r.sun->errors.shOnly.mean) << name(c);
        std::printf(
            "%s %s: direction off by %.4f deg, irradiance %.4f (want %.4f), residual %.2e of L00, "
            "%d texels; errors mean/max SH only %.4f/%.4f, sun + residual %.4f/%.4f\n",
            name(c).c_str(), std::string(frameName(frame)).c_str(), angleDeg, s.irradiance.x,
            wantIrradiance.x, worst, s.texels, r.sun->errors.shOnly.mean, r.sun->errors.shOnly.max,
            r.sun->errors.sunPlusResidual.mean, r.sun->errors.sunPlusResidual.max);
    }
}

INSTANTIATE_TEST_SUITE_P(Layouts, SunOnSyntheticSky,
                         ::testing::Values(Case{Layout::Equirect, 512, 256},
                                           Case{Layout::Angular, 256, 256},
                                           Case{Layout::Cross, 512, 384}),
                         [](const auto& p) { return std::string(layoutName(p.param.layout)); });

TEST(Sun, RotateTurnsTheSunWithTheCoefficients) {
    Image image = probe_test::renderSky(Layout::Equirect, 256, 128);
    probe_test::addSun(image, Layout::Equirect, probe_test::standardSun(), 16);
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.sun = true;
    const ProbeResult base = analyzeImage(image, o);
    o.rotateDegrees = 75;
    const ProbeResult turned = analyzeImage(image, o);
    ASSERT_TRUE(base.sun->sun && turned.sun->sun);
    EXPECT_LT(
        glm::length(turned.sun->sun->direction - rotationAboutY(75) * base.sun->sun->direction),
        1e-12);
    const glm::dmat3 R = rotationAboutY(75);
    for (const auto& n : probe_test::randomDirections(20, 4)) {
        const glm::dvec3 a = evaluateIrradiance(turned.sun->residual, n);
        const glm::dvec3 b = evaluateIrradiance(base.sun->residual, glm::transpose(R) * n);
        EXPECT_NEAR(a.x, b.x, 1e-9 * std::abs(b.x));
    }
}

TEST(Sun, NoneInAProbeWithoutADominantLight) {
    const Image sky = probe_test::renderSky(Layout::Equirect, 128, 64);
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.sun = true;
    const ProbeResult r = analyzeImage(sky, o);
    ASSERT_TRUE(r.sun.has_value());
    EXPECT_FALSE(r.sun->sun.has_value());
    EXPECT_NE(r.sun->reason.find("no_dominant_light"), std::string::npos) << r.sun->reason;
    EXPECT_NE(r.sun->reason.find("times the median"), std::string::npos) << r.sun->reason;
    // The residual is then the probe's own SH.
    for (std::size_t k = 0; k < r.radiance.L.size(); ++k)
        EXPECT_EQ(r.sun->residual.L[k], r.radiance.L[k]);

    // A large bright area (a window, an overcast patch) is not compact.
    Image wide = sky;
    for (int y = 10; y < 30; ++y)
        for (int x = 20; x < 60; ++x)
            for (int c = 0; c < 3; ++c) wide.texel(x, y)[c] = 1e4f;
    const ProbeResult w = analyzeImage(wide, o);
    EXPECT_FALSE(w.sun->sun.has_value());
    EXPECT_NE(w.sun->reason.find("not compact"), std::string::npos) << w.sun->reason;
}

TEST(Sun, TheReasonCountsItsTexelsInWords) {
    // One bright texel: "1 texel above the threshold", not "1 texels".
    Image image = probe_test::renderSky(Layout::Equirect, 128, 64);
    for (int c = 0; c < 3; ++c) image.texel(40, 12)[c] = 5e4f;
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.sun = true;
    const ProbeResult r = analyzeImage(image, o);
    ASSERT_TRUE(r.sun && r.sun->sun) << (r.sun ? r.sun->reason : "");
    EXPECT_EQ(r.sun->reason.rfind("found: 1 texel above the threshold ", 0), 0u) << r.sun->reason;
}

TEST(Sun, WithoutSunTheResultHasNoReport) {
    const Image sky = probe_test::renderSky(Layout::Equirect, 64, 32);
    ProbeOptions o;
    o.layout = Layout::Equirect;
    EXPECT_FALSE(analyzeImage(sky, o).sun.has_value());
}

// Real probes: the figures are printed (docs/exports.md records them); on the sunny ones the
// sun + residual model must beat SH alone.
TEST(Sun, RealProbes) {
    const std::string dir = probe_test::sharedProbesDir();
    if (dir.empty()) GTEST_SKIP() << "../shared/probes is absent: real probes not checked";
    for (const char* file :
         {"rooitou_park_1k.hdr", "venice_sunset_1k.hdr", "kiara_1_dawn_1k.hdr"}) {
        const auto bytes = probe_test::readFileBytes(dir + "/polyhaven/" + file);
        ProbeOptions o;
        o.sun = true;
        const ProbeResult r = analyzeProbe(bytes, o);
        ASSERT_TRUE(r.sun.has_value());
        const SunReport& s = *r.sun;
        if (!s.sun) {
            std::printf("%s: no sun (%s)\n", file, s.reason.c_str());
            continue;
        }
        std::printf(
            "%s: direction (%.4f, %.4f, %.4f), irradiance (%.3f, %.3f, %.3f), %.3g sr, radius %.2f "
            "deg, "
            "%d texels; error mean/max SH only %.4f/%.4f, sun + residual %.4f/%.4f\n",
            file, s.sun->direction.x, s.sun->direction.y, s.sun->direction.z, s.sun->irradiance.x,
            s.sun->irradiance.y, s.sun->irradiance.z, s.sun->solidAngle, s.sun->angularRadiusDeg,
            s.sun->texels, s.errors.shOnly.mean, s.errors.shOnly.max, s.errors.sunPlusResidual.mean,
            s.errors.sunPlusResidual.max);
        EXPECT_LT(s.errors.sunPlusResidual.max, s.errors.shOnly.max) << file;
    }
}

}  // namespace
}  // namespace probe
