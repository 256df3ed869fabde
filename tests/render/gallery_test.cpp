// The page's probe gallery, web/probes/: every entry of index.json names a small
// 256 x 128 Radiance .hdr and a 128 x 64 PNG thumbnail that exist, decode and stay small; the
// downsample keeps the SH of its Poly Haven original (../shared/probes/polyhaven, when present);
// LICENSE.md names every original.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "probe/decode.h"
#include "probe/probe.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

const std::filesystem::path kGallery(PROBE_WEB_PROBES_DIR);
constexpr std::uintmax_t kMaxHdrBytes = 150 * 1024;

TEST(Gallery, IndexListsSmallDecodableProbesAndThumbnails) {
    const nlohmann::json index = nlohmann::json::parse(readText(kGallery / "index.json"));
    ASSERT_TRUE(index.is_array());
    EXPECT_EQ(index.size(), 4u);
    const std::string license = readText(kGallery / "LICENSE.md");
    EXPECT_NE(license.find("CC0"), std::string::npos);
    EXPECT_NE(license.find("https://polyhaven.com"), std::string::npos);
    for (const nlohmann::json& entry : index) {
        const std::string name = entry.at("name");
        SCOPED_TRACE(name);
        EXPECT_EQ(entry.at("layout"), "equirect");
        EXPECT_FALSE(entry.at("title").get<std::string>().empty());
        EXPECT_NE(license.find(name + "_1k.hdr"), std::string::npos) << "LICENSE.md names the original";

        const std::filesystem::path hdr = kGallery / entry.at("file").get<std::string>();
        ASSERT_TRUE(std::filesystem::exists(hdr)) << hdr;
        EXPECT_LT(std::filesystem::file_size(hdr), kMaxHdrBytes);
        const std::vector<std::uint8_t> bytes = readBytes(hdr);
        const Decoded decoded = decodeImage(bytes, DecodeOptions{});
        EXPECT_EQ(decoded.image.width, 256);
        EXPECT_EQ(decoded.image.height, 128);
        EXPECT_EQ(decoded.counts.nonfinite, 0u);

        const std::filesystem::path png = kGallery / entry.at("thumbnail").get<std::string>();
        ASSERT_TRUE(std::filesystem::exists(png)) << png;
        const Decoded thumbnail = decodeImage(readBytes(png), DecodeOptions{});
        EXPECT_EQ(thumbnail.image.width, 128);
        EXPECT_EQ(thumbnail.image.height, 64);

        // The downsample keeps the original's coefficients (a box-like filter keeps the energy).
        const std::filesystem::path original =
            std::filesystem::path(PROBE_SHARED_DIR) / "probes" / "polyhaven" / (name + "_1k.hdr");
        if (!std::filesystem::exists(original)) continue;
        ProbeOptions options;
        options.errorModel = false;
        const ProbeResult small = analyzeImage(decoded.image, options);
        const ProbeResult full = analyzeProbe(readBytes(original), options);
        double worst = 0.0;
        for (std::size_t k = 0; k < full.radiance.L.size(); ++k) {
            for (int c = 0; c < 3; ++c) {
                worst = std::max(worst, std::abs(small.radiance.L[k][c] - full.radiance.L[k][c]) / full.radiance.L[0][c]);
            }
        }
        EXPECT_LT(worst, 0.01) << "largest coefficient difference relative to L00";
    }
}

}  // namespace
}  // namespace probe::render
