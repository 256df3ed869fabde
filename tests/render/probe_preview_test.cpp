// From a probe to a preview (makePreviewRequest, EnvironmentCache), and real probes of
// ../shared/probes end to end: decode, analyze, resample, render. Set PROBE_RENDER_DUMP to a
// folder to keep the PNGs for a look.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "probe/decode.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/render/probe_preview.h"
#include "probe/resample.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

TEST(EnvironmentCache, MakesOncePerKeyAndDropsTheLeastRecentlyUsed) {
    EnvironmentCache cache(2);
    int made = 0;
    auto make = [&] {
        ++made;
        return Image(2, 1);
    };
    auto a = cache.get("a", make);
    EXPECT_EQ(cache.get("a", make), a);
    EXPECT_EQ(made, 1);
    cache.get("b", make);
    cache.get("a", make);
    cache.get("c", make);  // drops b
    EXPECT_EQ(made, 3);
    cache.get("a", make);
    EXPECT_EQ(made, 3);
    cache.get("b", make);
    EXPECT_EQ(made, 4);
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_THROW(cache.get("x", []() -> Image { throw std::runtime_error("no"); }), std::runtime_error);
    EXPECT_EQ(cache.size(), 2u);
}

TEST(ProbePreview, RequestCarriesTheProbesMatricesAndParams) {
    ProbeResult probe;
    probe.matrices.g[1][2] = 0.25;
    PreviewParams params{.size = 77, .exposureEv = -2.0, .tonemap = Tonemap::Aces, .background = false, .autoExposure = false};
    PreviewRequest r = makePreviewRequest(probe, params, std::make_shared<Image>(2, 1), "k");
    EXPECT_EQ(r.matrices.g[1][2], 0.25);
    EXPECT_EQ(r.size, 77);
    EXPECT_EQ(r.exposureEv, -2.0);
    EXPECT_EQ(r.tonemap, Tonemap::Aces);
    EXPECT_FALSE(r.background);
    EXPECT_EQ(r.backgroundEquirect, nullptr) << "no background: the image is not kept alive";
    EXPECT_EQ(backgroundKey("abc", Layout::Cross, Frame::Paper), "abc/cross/paper");
    EXPECT_EQ(backgroundKey("abc", Layout::Equirect, Frame::ThreeJs, "negative=clamp"), "abc/equirect/threejs?negative=clamp");
}

TEST(PreviewParams, ParsesTheContractsQueryAndRefusesBadValues) {
    PreviewParams p = parsePreviewParams({{"size", "65"}, {"exposure", "-1.5"}, {"tonemap", "aces"},
                                          {"background", "1"}, {"frame", "paper"}});
    EXPECT_EQ(p.size, 65);
    EXPECT_EQ(p.exposureEv, -1.5);
    EXPECT_EQ(p.tonemap, Tonemap::Aces);
    EXPECT_TRUE(p.background);
    EXPECT_EQ(canonicalPreviewParams(p), "size=65&exposure=-1.5&tonemap=aces&background=1");
    EXPECT_EQ(canonicalPreviewParams(parsePreviewParams({})), "size=256&exposure=auto&tonemap=none&background=0");
    EXPECT_EQ(parsePreviewParams({{"exposure", "+2"}}).exposureEv, 2.0);
    EXPECT_TRUE(parsePreviewParams({{"exposure", "auto"}}).autoExposure);
    EXPECT_TRUE(parsePreviewParams({}).autoExposure) << "exposure=auto is the default";
    EXPECT_FALSE(parsePreviewParams({{"exposure", "0"}}).autoExposure) << "an explicit EV wins";
    EXPECT_FALSE(parsePreviewParams({{"exposure", "auto"}, {"exposure", "1"}}).autoExposure) << "the last one wins";
    for (const QueryPairs& bad : std::vector<QueryPairs>{{{"size", "0"}},
                                                         {{"size", "4097"}},
                                                         {{"size", "12px"}},
                                                         {{"size", ""}},
                                                         {{"exposure", "nan"}},
                                                         {{"exposure", "1e9"}},
                                                         {{"exposure", "bright"}},
                                                         {{"tonemap", "filmic"}},
                                                         {{"background", "yes"}}}) {
        previewParamRefusal(bad);
    }
}

TEST(PreviewParams, AutoExposureTakesTheProbesEvLessItsNormalisation) {
    ProbeResult probe;
    probe.exposure.ev = 3.0;
    PreviewParams params;
    params.autoExposure = true;
    EXPECT_EQ(makePreviewRequest(probe, params).exposureEv, 3.0);
    probe.normalizationScale = 8.0;  // normalize=1 applied 2^3 already
    EXPECT_EQ(makePreviewRequest(probe, params).exposureEv, 0.0);
    params.autoExposure = false;
    params.exposureEv = -1.0;
    EXPECT_EQ(makePreviewRequest(probe, params).exposureEv, -1.0);
}

TEST(PreviewParams, MatricesFromTheDocumentsColumnMajorNumbers) {
    std::array<double, 16> r{}, g{}, b{};
    for (std::size_t i = 0; i < 16; ++i) r[i] = double(i);
    g[3] = 7.0;  // column 0, row 3
    const IrradianceMatrices M = matricesFromColumnMajor(r, g, b);
    EXPECT_EQ(M.r[1][2], 6.0);  // column 1, row 2
    EXPECT_EQ(M.g[0][3], 7.0);
    EXPECT_EQ(M.b[3][3], 0.0);
}

struct RealProbe {
    const char* file;
    Layout layout;
};

class RealProbes : public ::testing::TestWithParam<RealProbe> {};

TEST_P(RealProbes, PreviewWithBackgroundMatchesTheCpu) {
    const std::filesystem::path path = std::filesystem::path(PROBE_SHARED_DIR) / "probes" / GetParam().file;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is absent (no ../shared/probes here)";
    const std::vector<std::uint8_t> bytes = readBytes(path);
    const Decoded decoded = decodeImage(bytes, DecodeOptions{});
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        ProbeOptions options;
        options.layout = GetParam().layout;
        options.frame = frame;
        const ProbeResult probe = analyzeImage(decoded.image, options);
        EnvironmentCache environments;
        const std::string_view part(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        auto environment = environments.get(backgroundKey(GetParam().file, GetParam().layout, frame), [&] {
            return probeEnvironment({part}, probe.layout.layout, frame);
        });
        // Expose so that the mean radiance (E/pi of a uniform sky) lands at 0.18, as a user would.
        const double ev = std::round(std::log2(0.18 / std::max(probe.stats.mean.y, 1e-9)));
        PreviewParams params{.size = 128, .exposureEv = ev, .tonemap = Tonemap::None, .background = true, .autoExposure = false};
        PreviewRequest request = makePreviewRequest(probe, params, environment, backgroundKey(GetParam().file, GetParam().layout, frame));
        const RenderResult png = sharedRenderer().renderNow(request);
        ASSERT_TRUE(png.ok()) << png.error;
        const Rgba8 image = decodePng(png.png);
        int worst = 0;
        for (int row = 0; row < 128; ++row) {
            for (int column = 0; column < 128; ++column) {
                const glm::dvec2 p = pixelPosition(column, row, 128);
                const double r2 = glm::dot(p, p);
                if (std::abs(r2 - 1.0) < 1e-5) continue;
                EXPECT_EQ(image.at(column, row)[3], 255);  // sphere or background: opaque
                if (r2 > 1.0) continue;
                const glm::dvec3 v = std::exp2(ev) * evaluateIrradiance(probe.matrices, sphereNormal(p)) / std::acos(-1.0);
                for (int k = 0; k < 3; ++k) {
                    worst = std::max(worst, std::abs(int(image.at(column, row)[k]) - int(std::lround(255 * srgbEncode(v[k])))));
                }
            }
        }
        EXPECT_LE(worst, 1) << GetParam().file << " " << frameName(frame);
        if (const char* dump = std::getenv("PROBE_RENDER_DUMP")) {
            std::string name = std::filesystem::path(GetParam().file).stem().string() + "_" + std::string(frameName(frame)) + ".png";
            std::ofstream(std::filesystem::path(dump) / name, std::ios::binary)
                .write(reinterpret_cast<const char*>(png.png.data()), std::streamsize(png.png.size()));
        }
    }
}

TEST(ProbeEnvironment, SixFacesGiveTheSameEnvironmentAsTheirStrip) {
    const std::filesystem::path folder = std::filesystem::path(PROBE_SHARED_DIR) / "probes" / "debevec";
    if (!std::filesystem::exists(folder / "grace_cube")) GTEST_SKIP() << folder << " is absent";
    std::vector<std::vector<std::uint8_t>> faces;
    for (const char* face : {"px", "nx", "py", "ny", "pz", "nz"}) {
        faces.push_back(readBytes(folder / "grace_cube" / (std::string(face) + ".exr")));
    }
    std::vector<std::string_view> parts;
    for (const auto& f : faces) parts.emplace_back(reinterpret_cast<const char*>(f.data()), f.size());
    const std::vector<std::uint8_t> strip = readBytes(folder / "grace_strip.exr");
    const std::string_view stripPart(reinterpret_cast<const char*>(strip.data()), strip.size());
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        const Image fromFaces = probeEnvironment(parts, Layout::Faces, frame);
        const Image fromStrip = probeEnvironment({stripPart}, Layout::Strip, frame);
        ASSERT_EQ(fromFaces.rgb.size(), fromStrip.rgb.size());
        double worst = 0.0;
        for (std::size_t i = 0; i < fromFaces.rgb.size(); ++i) {
            worst = std::max(worst, double(std::abs(fromFaces.rgb[i] - fromStrip.rgb[i])));
        }
        EXPECT_LT(worst, 1e-3) << frameName(frame);
    }
    EXPECT_THROW(probeEnvironment({stripPart}, Layout::Angular, Frame::ThreeJs), Error);  // 6:1 is not 1:1
}

INSTANTIATE_TEST_SUITE_P(Shared, RealProbes,
                         ::testing::Values(RealProbe{"probulator/pisa.hdr", Layout::Equirect},
                                           RealProbe{"polyhaven/venice_sunset_1k.hdr", Layout::Equirect},
                                           RealProbe{"debevec/grace_probe_250.exr", Layout::Angular},
                                           RealProbe{"debevec/grace_strip.exr", Layout::Strip}),
                         [](const auto& testInfo) {
                             std::string name = std::filesystem::path(testInfo.param.file).stem().string();
                             for (char& c : name) if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

}  // namespace
}  // namespace probe::render
