// A 16384 x 8192 synthetic probe written to a temporary float EXR and projected while
// OpenImageIO decodes it (stream.h): right coefficients, bounded memory.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <vector>

#include "probe/probe.h"
#include "probe/projection.h"
#include "probe/stream.h"

namespace {

using namespace probe;
using std::numbers::pi;

// Writes a W x H zip EXR whose rows are a + b cos(theta) (an equirect of a + b y).
void writeRowsExr(const std::filesystem::path& path, int W, int H, double a, double b,
                  OIIO::TypeDesc type) {
    auto out = OIIO::ImageOutput::create(path.string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(W, H, 3, type);
    spec.attribute("compression", "zip");
    ASSERT_TRUE(out->open(path.string(), spec));
    std::vector<float> rows(std::size_t(W) * 3 * 16);
    for (int y = 0; y < H; y += 16) {
        for (int j = 0; j < 16; ++j) {
            const float v = float(a + b * std::cos(pi * (y + j + 0.5) / H));
            std::fill(rows.begin() + std::size_t(j) * W * 3, rows.begin() + std::size_t(j + 1) * W * 3, v);
        }
        ASSERT_TRUE(out->write_scanlines(y, y + 16, 0, OIIO::TypeDesc::FLOAT, rows.data()));
    }
    out->close();
}

// L(d) = a + b y (paper frame, y up): each equirect row is constant, a + b cos(theta).
// L00 = a sqrt(4 pi), L1-1 = b sqrt(4 pi / 3), the others 0.
TEST(Stream, Streams16384x8192) {
    const int W = 16384, H = 8192;
    const double a = 2.0, b = 1.5;
    const auto path = std::filesystem::temp_directory_path() /
                      ("core-stream-" + std::to_string(::getpid()) + ".exr");
    writeRowsExr(path, W, H, a, b, OIIO::TypeDesc::FLOAT);
    if (HasFatalFailure()) return;
    rusage before{};
    getrusage(RUSAGE_SELF, &before);
    StreamOptions options;
    ProbeResult r;
    ASSERT_TRUE(streamingPays(path.string(), options.probe));
    r = analyzeProbeFile(path.string(), options);
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    std::filesystem::remove(path);
    EXPECT_EQ(r.width, W);
    EXPECT_EQ(r.height, H);
    // threejs frame: L1-1 (y) is unchanged by x -> -x.
    EXPECT_NEAR(r.radiance.L[0].x, a * std::sqrt(4 * pi), 1e-5);
    EXPECT_NEAR(r.radiance.L[1].y, b * std::sqrt(4 * pi / 3), 1e-5);
    for (int k = 2; k < 9; ++k) EXPECT_NEAR(r.radiance.L[k].z, 0.0, 1e-5) << k;
    EXPECT_NEAR(r.stats.solidAngleSum, 4 * pi, 1e-9);
    // The decoded image alone would be 1.5 GiB; the stream keeps one band of scanlines.
    EXPECT_LT(after.ru_maxrss, 512L * 1024) << "peak RSS " << after.ru_maxrss / 1024 << " MiB";
}

// The server's path: analyzeProbe on the bytes of an upload streams an image of
// kStreamingTexels or more (8192 x 4096 here; constant rows compress to a small zip EXR), with
// the same coefficients as the file path and without holding the 400 MiB of decoded floats.
TEST(Stream, AnalyzeProbeStreamsLargeUploadsFromMemory) {
    const int W = 8192, H = 4096;
    const double a = 0.5, b = 2.0;
    const auto path = std::filesystem::temp_directory_path() /
                      ("core-bytes-" + std::to_string(::getpid()) + ".exr");
    writeRowsExr(path, W, H, a, b, OIIO::TypeDesc::HALF);
    if (HasFatalFailure()) return;
    std::ifstream in(path, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_LT(bytes.size(), std::size_t(64) << 20);
    const ProbeResult fromFile = analyzeProbeFile(path.string(), StreamOptions{});
    std::filesystem::remove(path);
    const ProbeResult fromBytes = analyzeProbe(bytes, ProbeOptions{});
    rusage after{};
    getrusage(RUSAGE_SELF, &after);
    EXPECT_EQ(fromBytes.width, W);
    for (int k = 0; k < 9; ++k) {
        EXPECT_EQ(fromBytes.radiance.L[k].x, fromFile.radiance.L[k].x) << k;
        EXPECT_EQ(fromBytes.radiance.L[k].z, fromFile.radiance.L[k].z) << k;
    }
    EXPECT_NEAR(fromBytes.radiance.L[1].y, b * std::sqrt(4 * pi / 3), 1e-3);  // half-float rows
    // Decoding whole would hold ~800 MiB (OpenImageIO's buffer and the image).
    EXPECT_LT(after.ru_maxrss, 512L * 1024) << "peak RSS " << after.ru_maxrss / 1024 << " MiB";
}

}  // namespace
