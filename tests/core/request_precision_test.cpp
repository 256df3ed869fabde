// A request's `precision` (ProbeOptions::precision) reaches the projection on every path of
// analyzeProbe: the fused row-block readers (Radiance, OpenEXR, PFM), OpenImageIO (the whole
// image, and streamed), the whole-image decode (sun=1, raw .float) and six faces. On each, the
// coefficients are those of project() of the decoded image with the same precision, bit for
// bit, and precision=double agrees with the double texel-integrating oracle
// (GeometrySource::PerTexel) to 1e-12 of the largest coefficient, the float default to ~1e-7.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "bytes.h"
#include "probe/decode.h"
#include "probe/probe.h"
#include "probe/stream.h"
#include "reference.h"

namespace {

namespace OIIO = OIIO_NAMESPACE;
using probe::Image;
using probe::Layout;
using probe::SumPrecision;
using probe_test::Bytes;
using probe_test::span;

// `image` written as `format` in memory by OpenImageIO's writer, as 32-bit floats.
Bytes encode(const std::string& format, const Image& image) {
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput out(buffer);
    auto writer = OIIO::ImageOutput::create(format);
    if (!writer) throw std::runtime_error("no OpenImageIO writer for " + format);
    writer->set_ioproxy(&out);
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::FLOAT);
    if (!writer->open("memory." + format, spec, OIIO::ImageOutput::Create))
        throw std::runtime_error("open: " + writer->geterror());
    if (!writer->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data()))
        throw std::runtime_error("write: " + writer->geterror());
    writer->close();
    return Bytes(buffer.begin(), buffer.end());
}

// A colour PFM written by hand (OpenImageIO writes none): "PF", the size, a negative scale
// for little-endian, then the rows bottom-up.
Bytes pfm(const Image& image) {
    const std::string header =
        "PF\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n-1.0\n";
    Bytes bytes(header.begin(), header.end());
    for (int y = image.height - 1; y >= 0; --y)
        for (int i = 0; i < 3 * image.width; ++i) {
            const auto u = std::bit_cast<std::uint32_t>(image.row(y)[i]);
            for (int b = 0; b < 4; ++b) bytes.push_back(std::uint8_t((u >> (8 * b)) & 0xffu));
        }
    return bytes;
}

// A smooth sky with a bright spot: values over several decades, as real probes have.
Image skyWithSpot(int w, int h) {
    Image image(w, h);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> noise(0.9f, 1.1f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = image.texel(x, y);
            const float sky = 0.2f + 2.0f * float(h - y) / float(h);
            const bool spot = std::abs(x - w / 3) < 2 && std::abs(y - h / 4) < 2;
            for (int c = 0; c < 3; ++c)
                p[c] = (spot ? 5000.0f : sky * (0.6f + 0.2f * float(c))) * noise(rng);
        }
    return image;
}

probe::ProbeOptions request(SumPrecision precision) {
    probe::ProbeOptions o;
    o.frame = probe::Frame::Paper;  // the projection's own frame: compared with project()
    o.precision = precision;
    return o;
}

probe::ProjectOptions projection(SumPrecision precision, probe::GeometrySource geometry) {
    probe::ProjectOptions o;
    o.order = 2;
    o.precision = precision;
    o.geometry = geometry;
    return o;
}

// The largest |a - b| over coefficients and channels, relative to the largest |b|.
double relativeError(const probe::RadianceSH& a, const probe::RadianceSH& b) {
    double worst = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < b.L.size(); ++k)
        for (int c = 0; c < 3; ++c) {
            scale = std::max(scale, std::abs(b.L[k][c]));
            worst = std::max(worst, std::abs(a.L[k][c] - b.L[k][c]));
        }
    return worst / scale;
}

void expectSameBits(const probe::RadianceSH& a, const probe::RadianceSH& b,
                    const std::string& what) {
    ASSERT_EQ(a.L.size(), b.L.size()) << what;
    for (std::size_t k = 0; k < a.L.size(); ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(a.L[k][c], b.L[k][c]) << what << " k " << k << " c " << c;
}

// One path of analyzeProbe on `bytes` (`analyze`), for both precisions: the same bits as
// project() of `decoded` with that precision, and within the bounds of the oracle.
template <class Analyze>
void checkPath(const std::string& what, const Image& decoded, Layout layout, Analyze analyze) {
    const probe::Projection oracle =
        project(decoded, layout, projection(SumPrecision::Double, probe::GeometrySource::PerTexel));
    double errors[2] = {0, 0};
    for (SumPrecision precision : {SumPrecision::Float, SumPrecision::Double}) {
        const probe::ProbeResult r = analyze(request(precision));
        EXPECT_EQ(r.precision, precision) << what;
        const probe::Projection direct =
            project(decoded, layout, projection(precision, probe::GeometrySource::Tables));
        expectSameBits(r.radiance, direct.radiance,
                       what + " " + std::string(precisionName(precision)));
        errors[precision == SumPrecision::Double] = relativeError(r.radiance, oracle.radiance);
    }
    std::printf("%-44s float %.1e, double %.1e of the largest coefficient\n", what.c_str(),
                errors[0], errors[1]);
    EXPECT_LT(errors[0], 2e-7) << what;
    EXPECT_LE(errors[1], 1e-12) << what;
}

// Six faces px nx py ny pz nz (analyzeFaces) against the strip they assemble into.
void checkFaces(const std::string& what, const std::vector<Bytes>& faces) {
    std::vector<Image> decoded;
    for (const Bytes& face : faces) decoded.push_back(probe::decodeImage(span(face), {}).image);
    const Image strip = probe::assembleFaces(
        {&decoded[0], &decoded[1], &decoded[2], &decoded[3], &decoded[4], &decoded[5]});
    checkPath(what, strip, Layout::Strip, [&](probe::ProbeOptions o) {
        return probe::analyzeFaces({span(faces[0]), span(faces[1]), span(faces[2]), span(faces[3]),
                                    span(faces[4]), span(faces[5])},
                                   o);
    });
}

probe::ProbeResult analyzeBytes(const Bytes& bytes, probe::ProbeOptions o) {
    return probe::analyzeProbe(span(bytes), o);
}

}  // namespace

// Radiance, OpenEXR and PFM (our readers, fused by row blocks), TIFF (OpenImageIO, the whole
// image below the streaming size), written from one image.
TEST(RequestPrecision, EveryReaderProjectsWithTheRequestedPrecision) {
    const Image image = skyWithSpot(128, 64);
    for (const char* format : {"hdr", "exr", "pfm", "tif"}) {
        const Bytes bytes = std::string(format) == "pfm" ? pfm(image) : encode(format, image);
        const Image decoded = probe::decodeImage(span(bytes), {}).image;
        checkPath(std::string(format) + " (analyzeProbe)", decoded, Layout::Equirect,
                  [&](probe::ProbeOptions o) { return analyzeBytes(bytes, o); });
    }
}

// OpenImageIO streamed by rows (what analyzeProbe does above kStreamingTexels), sun=1 (the
// whole image decoded first) and Debevec's raw .float.
TEST(RequestPrecision, StreamedWholeImageAndRawPathsProjectWithIt) {
    const Image image = skyWithSpot(128, 64);
    const Bytes tif = encode("tif", image);
    const Image decoded = probe::decodeImage(span(tif), {}).image;
    checkPath("tif (streamed, analyzeProbeBytes)", decoded, Layout::Equirect,
              [&](probe::ProbeOptions o) {
                  probe::StreamOptions so;
                  so.probe = o;
                  return probe::analyzeProbeBytes(span(tif), so);
              });
    checkPath("tif sun=1 (whole image)", decoded, Layout::Equirect, [&](probe::ProbeOptions o) {
        o.sun = true;
        return analyzeBytes(tif, o);
    });

    Image square = skyWithSpot(64, 64);
    Bytes raw;
    for (float v : square.rgb) {
        const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
        raw.insert(raw.end(), b, b + sizeof v);  // little-endian on every machine we build on
    }
    probe::DecodeOptions rawDecode;
    rawDecode.raw = probe::RawFloat::LittleEndian;
    const Image rawDecoded = probe::decodeImage(span(raw), rawDecode).image;
    // A raw .float is square: an angular map (its oracle is slow, the exact disc solid angle
    // of every texel: 64 x 64).
    checkPath(
        "raw .float angular", rawDecoded, Layout::Angular,
        [&](probe::ProbeOptions o) {
            o.decode = rawDecode;
            o.layout = Layout::Angular;
            return analyzeBytes(raw, o);
        });
}

// Six faces (analyzeFaces): the same bits as project() of the strip they assemble into, and
// within the oracle's bounds.
TEST(RequestPrecision, SixFacesProjectWithIt) {
    std::vector<Bytes> faces;
    for (int f = 0; f < 6; ++f) {
        Image face = skyWithSpot(16, 16);
        for (float& v : face.rgb) v *= float(f + 1);
        faces.push_back(encode("exr", face));
    }
    checkFaces("six 16x16 faces (exr)", faces);
}

// Debevec's Grace Cathedral cube faces (six 256x256 half EXR faces, ../shared/probes): double
// within 1e-12 of the oracle, float within 2e-7.
TEST(RequestPrecision, GraceCubeFacesMeetTheOracle) {
    const std::string shared = probe_test::sharedProbesDir();
    const std::string dir = shared + "/debevec/grace_cube";
    if (shared.empty() || !std::filesystem::exists(dir + "/px.exr"))
        GTEST_SKIP() << "no " << dir << ": the grace cube faces are in ../shared/probes";
    std::vector<Bytes> faces;
    for (const char* name : {"px", "nx", "py", "ny", "pz", "nz"})
        faces.push_back(probe_test::readFileBytes(dir + "/" + name + ".exr"));
    checkFaces("grace cube faces 6x256x256", faces);
}

// The real probes: the page's four (web/probes, always here) and Poly Haven's rooitou_park
// (../shared/probes; skipped, saying so, when that folder is absent).
TEST(RequestPrecision, RealEquirectProbesMeetTheOracle) {
    std::vector<std::string> paths;
    for (const char* name : {"forest_slope", "rooitou_park", "studio_small_03", "venice_sunset"})
        paths.push_back(std::string(PROBE_SOURCE_DIR) + "/web/probes/" + name + ".hdr");
    const std::string shared = probe_test::sharedProbesDir();
    const std::string big = shared + "/polyhaven/rooitou_park_1k.hdr";
    if (!shared.empty() && std::filesystem::exists(big))
        paths.push_back(big);
    else
        std::printf("SKIPPED the 1024 x 512 rooitou_park_1k.hdr: no %s\n", big.c_str());
    for (const std::string& path : paths) {
        const Bytes bytes = probe_test::readFileBytes(path);
        const Image decoded = probe::decodeImage(span(bytes), {}).image;
        checkPath(std::filesystem::path(path).filename().string(), decoded, Layout::Equirect,
                  [&](probe::ProbeOptions o) { return analyzeBytes(bytes, o); });
    }
}
