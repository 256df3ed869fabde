// The one analysis pipeline (core/src/block_analysis.h): every reader feeds one pass by row
// blocks, and sun=1 and model=auto take what they need from that pass and from rows read
// again, never from a decoded image. Held here to the whole-image computations they replace:
//  - the luminance scan (peak and exact median) against a direct scan of every texel, with the
//    texels that see a direction told by texelGeometry, for every block size and thread;
//  - sun=1 from PFM, OpenEXR, TIFF (OpenImageIO, read in row order) and 16-bit PNG bytes (read
//    again by opening it anew), at 1, 2 and 3 threads, bit for bit the extraction of the
//    decoded image (extractSun on the whole image);
//  - model=auto's order 2 error bit for bit that of the whole image's reference;
//  - six faces as one strip: the strip image's coefficients and sun.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "probe/irradiance.h"
#include "probe/probe.h"
#include "probe/sun.h"
#include "sky_and_sun.h"
#include "sun_pass.h"

namespace probe {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------- the luminance scan

struct DirectScan {
    std::int64_t peak = -1;
    double peakLuminance = 0.0;
    float median = 0.0f;
};

// Whether the detector counts a texel (sun.h): a disc texel whose centre is in the disc, a
// cube layout's texel with a solid angle (texelGeometry), every equirect texel.
bool counted(Layout layout, int w, int h, int x, int y) {
    if (layout == Layout::Angular || layout == Layout::MirrorBall) {
        const double u = 2.0 * (x + 0.5) / w - 1.0, v = 1.0 - 2.0 * (y + 0.5) / h;
        return u * u + v * v <= 1.0;
    }
    return texelGeometry(layout, w, h, x, y).solidAngle > 0;
}

// Every texel the detector counts, in row-major order.
DirectScan directScan(const Image& image, Layout layout) {
    DirectScan s;
    std::vector<float> lums;
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            if (!counted(layout, image.width, image.height, x, y)) continue;
            const float* t = image.texel(x, y);
            const double l = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
            lums.push_back(float(l));
            if (s.peak < 0 || l > s.peakLuminance)
                s.peak = std::int64_t(y) * image.width + x, s.peakLuminance = l;
        }
    std::sort(lums.begin(), lums.end());
    s.median = lums[lums.size() / 2];
    return s;
}

// Random radiance with negatives, zeros, repeated values and the peak value twice.
Image randomImage(int w, int h, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.2f, 3.0f);
    Image im(w, h);
    for (float& v : im.rgb) v = u(rng);
    for (int i = 0; i < w * h / 7; ++i) {
        float* t = im.texel(int(rng() % unsigned(w)), int(rng() % unsigned(h)));
        t[0] = t[1] = t[2] = (i % 2) ? 0.0f : 1.5f;
    }
    for (int k = 0; k < 2; ++k) {
        float* t = im.texel(int(rng() % unsigned(w)), int(rng() % unsigned(h)));
        t[0] = t[1] = t[2] = 50.0f;
    }
    return im;
}

TEST(LuminanceScan, PeakAndMedianAreThoseOfEveryTexel) {
    struct Shape {
        Layout layout;
        int w, h;
    };
    for (const Shape& s : {Shape{Layout::Equirect, 64, 32}, Shape{Layout::Angular, 45, 45},
                           Shape{Layout::MirrorBall, 32, 32}, Shape{Layout::Cross, 48, 36},
                           Shape{Layout::Cross, 36, 48}, Shape{Layout::Strip, 60, 10}}) {
        for (std::uint32_t seed : {1u, 2u, 3u}) {
            const Image im = randomImage(s.w, s.h, seed);
            const DirectScan want = directScan(im, s.layout);
            for (int blockRows : {1, 3, 8, s.h}) {
                const int workers = 3;
                detail::LuminanceScanner scanner(s.layout, s.w, s.h, blockRows, workers);
                // Blocks from the last to the first, on rotating workers.
                for (int y0 = ((s.h - 1) / blockRows) * blockRows, b = 0; y0 >= 0;
                     y0 -= blockRows, ++b)
                    scanner.addBlock(y0, std::min(blockRows, s.h - y0), im.row(y0), b % workers);
                const detail::LuminanceScan got = scanner.finish();
                // The same without the values kept: the median's bucket from a second pass.
                detail::LuminanceScanner twice(s.layout, s.w, s.h, blockRows, workers, false);
                for (int y0 = 0, b = 0; y0 < s.h; y0 += blockRows, ++b)
                    twice.addBlock(y0, std::min(blockRows, s.h - y0), im.row(y0), b % workers);
                ASSERT_TRUE(twice.needsSecondPass());
                for (int y0 = ((s.h - 1) / blockRows) * blockRows; y0 >= 0; y0 -= blockRows)
                    twice.collect(y0, std::min(blockRows, s.h - y0), im.row(y0));
                const detail::LuminanceScan again = twice.finish();
                const std::string what = std::string(layoutName(s.layout)) + " " +
                                         std::to_string(s.w) + "x" + std::to_string(s.h) +
                                         " seed " + std::to_string(seed) + " block rows " +
                                         std::to_string(blockRows);
                EXPECT_EQ(got.peak, want.peak) << what;
                EXPECT_EQ(got.peakLuminance, want.peakLuminance) << what;
                EXPECT_EQ(got.medianLuminance, double(want.median)) << what;
                EXPECT_EQ(again.peak, want.peak) << what << ", two passes";
                EXPECT_EQ(again.medianLuminance, double(want.median)) << what << ", two passes";
            }
        }
    }
}

// ---------------------------------------------------------------- sun=1 and model=auto

Bytes pfmBytes(const Image& im) {
    const std::string head =
        "PF\n" + std::to_string(im.width) + " " + std::to_string(im.height) + "\n-1.0\n";
    Bytes out(head.begin(), head.end());
    for (int y = im.height - 1; y >= 0; --y) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(im.row(y));
        out.insert(out.end(), p, p + sizeof(float) * 3 * std::size_t(im.width));
    }
    return out;
}

Bytes oiioBytes(const Image& im, const std::string& name, OIIO::TypeDesc type) {
    const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                       ("pipeline_test_" + std::to_string(::getpid()) + name);
    auto out = OIIO::ImageOutput::create(path.string());
    EXPECT_TRUE(out) << name;
    if (!out) return {};
    out->open(path.string(), OIIO::ImageSpec(im.width, im.height, 3, type));
    out->write_image(OIIO::TypeDesc::FLOAT, im.rgb.data());
    out->close();
    std::ifstream in(path, std::ios::binary);
    Bytes b{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    std::filesystem::remove(path);
    return b;
}

void expectSameSh(const RadianceSH& a, const RadianceSH& b, const std::string& what) {
    ASSERT_EQ(a.L.size(), b.L.size()) << what;
    for (std::size_t k = 0; k < a.L.size(); ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(a.L[k][c], b.L[k][c]) << what << " k " << k << " c " << c;
}

// The sun report of r (paper frame, nothing applied after the projection) against extractSun
// on the whole decoded image.
void expectSunOfImage(const ProbeResult& r, const Image& image, Layout layout,
                      const std::string& what) {
    ASSERT_TRUE(r.sun.has_value()) << what;
    const SunExtraction e = extractSun(image, layout, r.radiance);
    EXPECT_EQ(r.sun->reason, e.reason) << what;
    EXPECT_EQ(r.sun->peakLuminance, e.peakLuminance) << what;
    EXPECT_EQ(r.sun->medianLuminance, e.medianLuminance) << what;
    EXPECT_EQ(r.sun->threshold, e.threshold) << what;
    expectSameSh(r.sun->residual, e.residual, what + ", residual");
    ASSERT_EQ(r.sun->sun.has_value(), e.sun.has_value()) << what;
    if (e.sun) {
        EXPECT_EQ(r.sun->sun->direction, e.sun->direction) << what;
        EXPECT_EQ(r.sun->sun->irradiance, e.sun->irradiance) << what;
        EXPECT_EQ(r.sun->sun->texels, e.sun->texels) << what;
        EXPECT_EQ(r.sun->errors.sunPlusResidual.max, e.errors.sunPlusResidual.max) << what;
        EXPECT_EQ(r.sun->errors.shOnly.max, e.errors.shOnly.max) << what;
    }
}

struct Encoded {
    std::string name;
    Bytes bytes;
};

std::vector<Encoded> encodings(const Image& im) {
    return {{"pfm", pfmBytes(im)},
            {"exr", oiioBytes(im, ".exr", OIIO::TypeDesc::FLOAT)},
            {"tif", oiioBytes(im, ".tif", OIIO::TypeDesc::FLOAT)},
            {"png16", oiioBytes(im, ".png", OIIO::TypeDesc::UINT16)}};
}

TEST(Pipeline, SunFromEveryReaderIsTheDecodedImagesExtraction) {
    struct Shape {
        Layout layout;
        int w, h;
    };
    for (const Shape& s : {Shape{Layout::Equirect, 256, 128}, Shape{Layout::Angular, 128, 128},
                           Shape{Layout::Cross, 192, 144}}) {
        Image im = probe_test::renderSky(s.layout, s.w, s.h);
        probe_test::addSun(im, s.layout, probe_test::standardSun(), 16);
        for (const Encoded& e : encodings(im)) {
            const Image decoded = decodeImage(e.bytes, {}).image;
            for (int threads : {1, 2, 3}) {
                ProbeOptions o;
                o.frame = Frame::Paper;
                o.sun = true;
                o.decode.threads = threads;
                const std::string what = std::string(layoutName(s.layout)) + " " + e.name +
                                         ", threads " + std::to_string(threads);
                const ProbeResult r = analyzeProbe(e.bytes, o);
                expectSunOfImage(r, decoded, s.layout, what);
                if (e.name != "png16") {
                    EXPECT_TRUE(r.sun->sun.has_value()) << what << ": " << r.sun->reason;
                }
            }
        }
    }
}

// Above kSunPlaneTexels the median's values come from a second pass over the rows (bounded
// memory): the same extraction as the decoded image's.
TEST(Pipeline, SunOfALargeImageReadsItsRowsTwice) {
    const int h = 1456, w = 2 * h;  // 4.24 M texels
    ASSERT_GT(std::int64_t(w) * h, detail::kSunPlaneTexels);
    Image im(w, h);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> sky(0.5f, 1.5f);
    for (float& v : im.rgb) v = sky(rng);
    for (int y = 400; y < 404; ++y)
        for (int x = 900; x < 904; ++x) {
            float* t = im.texel(x, y);
            t[0] = t[1] = t[2] = 2e5f;
        }
    const Bytes bytes = pfmBytes(im);
    for (int threads : {1, 2}) {
        ProbeOptions o;
        o.frame = Frame::Paper;
        o.sun = true;
        o.decode.threads = threads;
        const ProbeResult r = analyzeProbe(bytes, o);
        expectSunOfImage(r, im, Layout::Equirect, "4k, threads " + std::to_string(threads));
        EXPECT_TRUE(r.sun->sun.has_value()) << r.sun->reason;
    }
}

TEST(Pipeline, ModelChoiceErrorIsThatOfTheWholeImagesReference) {
    Image im = probe_test::renderSky(Layout::Equirect, 256, 128);
    probe_test::addSun(im, Layout::Equirect, probe_test::standardSun(), 16);
    for (const Encoded& e : encodings(im)) {
        const Image decoded = decodeImage(e.bytes, {}).image;
        const std::vector<glm::dvec3> reference =
            IrradianceReference(decoded, Layout::Equirect).at(modelErrorNormals());
        ProbeOptions fixed;
        fixed.frame = Frame::Paper;
        const RadianceSH order2 = analyzeProbe(e.bytes, fixed).radiance;
        const ChannelError want = channelError(reference, modelErrorNormals(), [&](glm::dvec3 n) {
            return evaluateIrradiance(order2, n);
        });
        for (int threads : {1, 2, 3}) {
            ProbeOptions o = fixed;
            o.autoModel = true;
            o.decode.threads = threads;
            const ProbeResult r = analyzeProbe(e.bytes, o);
            ASSERT_TRUE(r.model.has_value()) << e.name;
            EXPECT_EQ(r.model->candidates[1].error.worst, want.worst)
                << e.name << ", threads " << threads;
            EXPECT_EQ(r.model->candidates[1].error.byChannel, want.byChannel) << e.name;
        }
    }
}

TEST(Pipeline, SixFacesAreTheirStrip) {
    const int F = 32;
    Image strip = probe_test::renderSky(Layout::Strip, 6 * F, F);
    probe_test::addSun(strip, Layout::Strip, probe_test::standardSun(), 16);
    std::array<Bytes, 6> faces;
    for (int f = 0; f < 6; ++f) {
        Image face(F, F);
        for (int y = 0; y < F; ++y)
            std::memcpy(face.texel(0, y), strip.texel(f * F, y), sizeof(float) * 3 * F);
        faces[std::size_t(f)] = pfmBytes(face);
    }
    const std::array<std::span<const std::uint8_t>, 6> spans = {faces[0], faces[1], faces[2],
                                                                faces[3], faces[4], faces[5]};
    for (int threads : {1, 2, 3}) {
        ProbeOptions o;
        o.frame = Frame::Paper;
        o.sun = true;
        o.decode.threads = threads;
        const ProbeResult r = analyzeFaces(spans, o);
        EXPECT_EQ(r.layout.layout, Layout::Faces);
        EXPECT_EQ(r.width, F);
        ProbeOptions asStrip = o;
        asStrip.layout = Layout::Strip;
        const ProbeResult s = analyzeImage(strip, asStrip);
        expectSameSh(r.radiance, s.radiance, "faces, threads " + std::to_string(threads));
        expectSunOfImage(r, strip, Layout::Strip, "faces, threads " + std::to_string(threads));
        EXPECT_TRUE(r.sun->sun.has_value()) << r.sun->reason;
    }
}

}  // namespace
}  // namespace probe
