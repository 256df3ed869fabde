// exposure=auto previews of the brightest probes of ../shared/probes/polyhaven: at
// exposure 0 (tonemap none) their spheres clip; with the probe's auto exposure (exposure.h,
// the mean of E(n)/pi to 0.18) they are neither black nor clipped. The numbers are printed and
// recorded as test properties. Set PROBE_RENDER_DUMP to a folder to keep the PNGs
// (<probe>_exposure0.png, <probe>_auto.png; docs/exposure_before.png and _after.png are those
// of rooitou_park, 256 px).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "probe/probe.h"
#include "probe/render/probe_preview.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

double srgbDecode(std::uint8_t byte) {
    const double c = byte / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

struct SphereStats {
    int pixels = 0;
    double clippedFraction = 0.0;  // sphere pixels with any channel at 255
    double meanLuminance = 0.0;    // of the linear (decoded) sRGB bytes, Rec. 709, 1 = full scale
};

SphereStats measure(const Rgba8& image) {
    SphereStats s;
    int clipped = 0;
    double luminance = 0.0;
    for (int row = 0; row < image.height; ++row) {
        for (int column = 0; column < image.width; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, image.width);
            if (glm::dot(p, p) > 1.0) continue;
            const std::uint8_t* px = image.at(column, row);
            ++s.pixels;
            if (px[0] == 255 || px[1] == 255 || px[2] == 255) ++clipped;
            luminance += 0.2126 * srgbDecode(px[0]) + 0.7152 * srgbDecode(px[1]) + 0.0722 * srgbDecode(px[2]);
        }
    }
    s.clippedFraction = s.pixels ? double(clipped) / s.pixels : 0.0;
    s.meanLuminance = s.pixels ? luminance / s.pixels : 0.0;
    return s;
}

void dump(const std::string& name, const std::vector<std::uint8_t>& png) {
    if (const char* folder = std::getenv("PROBE_RENDER_DUMP")) {
        std::ofstream(std::filesystem::path(folder) / name, std::ios::binary)
            .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    }
}

class BrightProbes : public ::testing::TestWithParam<const char*> {};

TEST_P(BrightProbes, AutoExposureIsNeitherBlackNorClippedWhereExposureZeroClips) {
    const std::filesystem::path path = std::filesystem::path(PROBE_SHARED_DIR) / "probes" / "polyhaven" / GetParam();
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent (no ../shared/probes/polyhaven here)";
    const std::vector<std::uint8_t> bytes = readBytes(path);
    const ProbeResult probe = analyzeProbe(bytes, ProbeOptions{});  // threejs frame, order 2, mean statistic
    Renderer& renderer = sharedRenderer();
    ASSERT_TRUE(renderer.available()) << renderer.unavailableReason();
    SphereStats stats[2];
    for (int automatic = 0; automatic < 2; ++automatic) {
        const PreviewParams params = parsePreviewParams({{"size", "256"}, {"exposure", automatic ? "auto" : "0"}});
        const RenderResult r = renderer.renderNow(makePreviewRequest(probe, params));
        ASSERT_TRUE(r.ok()) << r.error;
        stats[automatic] = measure(decodePng(r.png));
        const std::string stem = std::filesystem::path(GetParam()).stem().string();
        dump(stem + (automatic ? "_auto.png" : "_exposure0.png"), r.png);
    }
    const SphereStats& before = stats[0];
    const SphereStats& after = stats[1];
    std::printf("%s: peak luminance %.0f, auto EV %.3f; exposure=0: %.2f%% of %d sphere pixels clipped, mean luminance %.3f;"
                " exposure=auto: %.2f%% clipped, mean luminance %.3f\n",
                GetParam(), probe.stats.peakLuminance, probe.exposure.ev, 100.0 * before.clippedFraction, before.pixels,
                before.meanLuminance, 100.0 * after.clippedFraction, after.meanLuminance);
    RecordProperty("clipped_exposure0", std::to_string(before.clippedFraction));
    RecordProperty("clipped_auto", std::to_string(after.clippedFraction));
    RecordProperty("mean_luminance_auto", std::to_string(after.meanLuminance));
    EXPECT_GT(before.clippedFraction, 0.3) << "exposure 0 should show the problem: much of the sphere clipped";
    EXPECT_LT(after.clippedFraction, 0.01) << "auto exposure: under 1% of the sphere clipped";
    EXPECT_GT(after.meanLuminance, 0.05) << "auto exposure: not black";
}

INSTANTIATE_TEST_SUITE_P(Polyhaven, BrightProbes,
                         ::testing::Values("rooitou_park_1k.hdr", "immenstadter_horn_1k.hdr", "studio_small_03_1k.hdr"),
                         [](const auto& testInfo) {
                             std::string name = std::filesystem::path(testInfo.param).stem().string();
                             for (char& c : name) if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

}  // namespace
}  // namespace probe::render
