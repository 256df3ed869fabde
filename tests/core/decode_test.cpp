// Decoding (decode.h): bad input of every kind is rejected with the right error kind, never a
// crash; limits decided from the header; non-finite and negative pixels; sRGB to linear; raw
// .float in both byte orders; half-float EXR. The test images are made here with OpenImageIO,
// so these tests need no shared files (those that use the shared probes skip without them).
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "bytes.h"
#include "probe/decode.h"
#include "probe/error.h"
#include "probe/probe.h"
#include "reference.h"

namespace {

namespace OIIO = OIIO_NAMESPACE;
using probe_test::Bytes;
using probe_test::span;
using probe_test::dvec3;

// Encodes `pixels` (w x h x channels of `type`, rows top-down) as `format` in memory, stored
// as `stored` (the pixel type by default).
Bytes encode(const std::string& format, int w, int h, int channels, OIIO::TypeDesc type,
             const void* pixels, OIIO::TypeDesc stored = OIIO::TypeDesc::UNKNOWN) {
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput out(buffer);
    auto writer = OIIO::ImageOutput::create(format);
    if (!writer) throw std::runtime_error("no OpenImageIO writer for " + format);
    writer->set_ioproxy(&out);
    OIIO::ImageSpec spec(w, h, channels, stored == OIIO::TypeDesc::UNKNOWN ? type : stored);
    spec.attribute("oiio:UnassociatedAlpha", 1);  // store the colour as given, not divided by alpha
    if (!writer->open("memory." + format, spec, OIIO::ImageOutput::Create))
        throw std::runtime_error("open: " + writer->geterror());
    if (!writer->write_image(type, pixels)) throw std::runtime_error("write: " + writer->geterror());
    writer->close();
    return Bytes(buffer.begin(), buffer.end());
}

Bytes encodeFloat(const std::string& format, int w, int h, const std::vector<float>& rgb) {
    return encode(format, w, h, 3, OIIO::TypeDesc::FLOAT, rgb.data());
}


// The floats of an image as a plain vector (Image::rgb has an allocator of its own).
std::vector<float> floats(const probe::Image& image) {
    return {image.rgb.begin(), image.rgb.end()};
}

// A smooth positive test image, w x h RGB.
std::vector<float> gradient(int w, int h) {
    std::vector<float> rgb;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            rgb.push_back(0.1f + float(x) / float(w));
            rgb.push_back(0.2f + float(y) / float(h));
            rgb.push_back(0.5f + 0.25f * float((x + y) % 3));
        }
    return rgb;
}

// Runs `f` and checks it throws probe::Error of `kind` (and `code` if given); returns the message.
template <class F>
std::string expectError(F&& f, probe::ErrorKind kind, const std::string& what,
                        const std::string& code = "") {
    try {
        f();
        ADD_FAILURE() << what << ": accepted";
    } catch (const probe::Error& e) {
        EXPECT_EQ(int(e.kind()), int(kind)) << what << ": " << e.what() << " (code " << e.code() << ")";
        if (!code.empty()) {
            EXPECT_EQ(e.code(), code) << what;
        }
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": threw a non-probe exception: " << e.what();
    }
    return {};
}

void expectUndecodable(const Bytes& bytes, const std::string& what) {
    const probe::DecodeOptions options;
    expectError([&] { probe::decodeImage(span(bytes), options); }, probe::ErrorKind::Undecodable, what);
}

// Refused, as one of the two: not an image of a type we read (Undecodable, 415
// unsupported_media), or one of a type we read that is truncated or corrupt (Unusable, 422
// corrupt_image and its kin); `corrupt`: it must be the second (its header is whole).
void expectRefused(const Bytes& bytes, const std::string& what, bool corrupt = false) {
    try {
        probe::decodeImage(span(bytes), {});
        ADD_FAILURE() << what << ": accepted";
    } catch (const probe::Error& e) {
        const bool notAnImage = e.kind() == probe::ErrorKind::Undecodable && e.code() == "unsupported_media";
        const bool damaged = e.kind() == probe::ErrorKind::Unusable &&
                             (e.code() == "corrupt_image" || e.code() == "no_channels" ||
                              e.code() == "wrong_shape" || e.code() == "empty_image");
        EXPECT_TRUE(notAnImage || damaged) << what << ": kind " << int(e.kind()) << " code " << e.code()
                                           << ": " << e.what();
        if (corrupt) {
            EXPECT_TRUE(damaged) << what << ": " << e.code() << ": " << e.what();
        }
    } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": threw a non-probe exception: " << e.what();
    }
}

// ---- Bad input ----

TEST(Decode, EmptyInputIsUndecodable) {
    const Bytes empty;
    expectUndecodable(empty, "empty");
    expectError([&] { probe::readHeader(span(empty), {}); }, probe::ErrorKind::Undecodable, "empty header");
}

TEST(Decode, RandomBytesAreUndecodable) {
    std::mt19937 rng(1234);
    for (std::size_t size : {1u, 2u, 7u, 64u, 1000u, 4096u, 65536u}) {
        Bytes bytes(size);
        for (auto& b : bytes) b = std::uint8_t(rng() & 0xff);
        expectUndecodable(bytes, "random " + std::to_string(size) + " bytes");
    }
}

// Magic bytes of real formats followed by garbage: each decoder must fail cleanly.
TEST(Decode, MagicFollowedByGarbageIsRefused) {
    using namespace std::string_literals;
    const std::vector<std::string> magics = {"#?RADIANCE\n"s, "\x76\x2f\x31\x01"s, "\x89PNG\r\n\x1a\n"s,
                                             "\xff\xd8\xff\xe0"s, "PF\n"s, "II*\0"s, "MM\0*"s};
    std::mt19937 rng(99);
    for (const std::string& magic : magics) {
        Bytes bytes(magic.begin(), magic.end());
        for (int i = 0; i < 300; ++i) bytes.push_back(std::uint8_t(rng() & 0xff));
        expectRefused(bytes, "magic " + std::to_string(std::uint8_t(magic[0])) + " + garbage");
    }
}

std::vector<std::size_t> truncationPoints(std::size_t size) {
    return {1, 10, 40, size / 4, size / 2, size - 16, size - 1};
}

TEST(Decode, TruncatedRadianceHdrIsCorrupt) {
    const Bytes hdr = encodeFloat("hdr", 64, 32, gradient(64, 32));
    ASSERT_NO_THROW(probe::decodeImage(span(hdr), {}));
    for (std::size_t n : truncationPoints(hdr.size()))
        expectRefused(Bytes(hdr.begin(), hdr.begin() + std::ptrdiff_t(n)),
                      "hdr truncated to " + std::to_string(n) + " of " + std::to_string(hdr.size()),
                      n >= hdr.size() / 4);
}

TEST(Decode, TruncatedOpenExrIsCorrupt) {
    const Bytes exr = encodeFloat("exr", 64, 32, gradient(64, 32));
    ASSERT_NO_THROW(probe::decodeImage(span(exr), {}));
    for (std::size_t n : truncationPoints(exr.size()))
        expectRefused(Bytes(exr.begin(), exr.begin() + std::ptrdiff_t(n)),
                      "exr truncated to " + std::to_string(n) + " of " + std::to_string(exr.size()),
                      n >= exr.size() / 4);
}

TEST(Decode, TruncatedSharedProbesAreCorrupt) {
    const std::string dir = probe_test::sharedProbesDir();
    if (dir.empty()) GTEST_SKIP() << "no shared probes folder at " << PROBE_SHARED_DIR << "/probes";
    for (const std::string file : {"/probulator/grace.hdr", "/debevec/grace_probe_250.exr"}) {
        const Bytes bytes = probe_test::readFileBytes(dir + file);
        ASSERT_NO_THROW(probe::decodeImage(span(bytes), {})) << file;
        for (std::size_t n : {bytes.size() / 3, bytes.size() - 100})
            expectRefused(Bytes(bytes.begin(), bytes.begin() + std::ptrdiff_t(n)),
                          file + " truncated to " + std::to_string(n), true);
    }
}

// ---- Limits, from the header ----

TEST(Decode, RadianceHeaderClaimingTenBillionPixelsIsTooLargeBeforeDecoding) {
    const std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n";
    Bytes bytes(header.begin(), header.end());
    bytes.resize(bytes.size() + 64, 0x80);
    const auto start = std::chrono::steady_clock::now();
    expectError([&] { probe::readHeader(span(bytes), {}); }, probe::ErrorKind::TooLarge, "readHeader");
    expectError([&] { probe::decodeImage(span(bytes), {}); }, probe::ErrorKind::TooLarge, "decodeImage");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LT(seconds, 2.0) << "the limit must be decided before decoding";
}

// A valid small file whose header is patched to claim 100000 x 100000 texels.
void patchInt32LE(Bytes& b, std::size_t at, std::int32_t v) {
    for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = std::uint8_t((std::uint32_t(v) >> (8 * i)) & 0xffu);
}

std::size_t find(const Bytes& b, const std::string& needle) {
    const auto it = std::search(b.begin(), b.end(), needle.begin(), needle.end());
    if (it == b.end()) throw std::runtime_error("not found: " + needle);
    return std::size_t(it - b.begin());
}

TEST(Decode, OpenExrDataWindowClaimingTenBillionPixelsIsTooLarge) {
    Bytes exr = encodeFloat("exr", 8, 4, gradient(8, 4));
    // dataWindow box2i: name, type, int32 size 16, then xMin yMin xMax yMax.
    const std::string attribute("dataWindow\0box2i\0", 17);
    const std::size_t at = find(exr, attribute) + attribute.size() + 4;
    patchInt32LE(exr, at + 8, 99999);
    patchInt32LE(exr, at + 12, 99999);
    expectError([&] { probe::readHeader(span(exr), {}); }, probe::ErrorKind::TooLarge, "exr header");
    expectError([&] { probe::decodeImage(span(exr), {}); }, probe::ErrorKind::TooLarge, "exr decode");
}

std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
    std::uint32_t c = 0xffffffffu;
    for (std::size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

TEST(Decode, PngHeaderClaimingTenBillionPixelsIsTooLarge) {
    std::vector<std::uint8_t> rgb(8 * 4 * 3, 100);
    Bytes png = encode("png", 8, 4, 3, OIIO::TypeDesc::UINT8, rgb.data());
    // IHDR: big-endian width and height right after the chunk type, then the CRC of type+data.
    const std::size_t type = find(png, "IHDR");
    for (std::size_t field : {type + 4, type + 8})
        for (int i = 0; i < 4; ++i) png[field + std::size_t(i)] = std::uint8_t((100000u >> (8 * (3 - i))) & 0xffu);
    const std::uint32_t crc = crc32(&png[type], 4 + 13);
    for (int i = 0; i < 4; ++i) png[type + 17 + std::size_t(i)] = std::uint8_t((crc >> (8 * (3 - i))) & 0xffu);
    expectError([&] { probe::readHeader(span(png), {}); }, probe::ErrorKind::TooLarge, "png header");
    expectError([&] { probe::decodeImage(span(png), {}); }, probe::ErrorKind::TooLarge, "png decode");
}

TEST(Decode, PfmHeaderClaimingTenBillionPixelsIsTooLarge) {
    const std::string header = "PF\n100000 100000\n-1.0\n";
    Bytes pfm(header.begin(), header.end());
    pfm.resize(pfm.size() + 120, 0);
    expectError([&] { probe::readHeader(span(pfm), {}); }, probe::ErrorKind::TooLarge, "pfm header");
    expectError([&] { probe::decodeImage(span(pfm), {}); }, probe::ErrorKind::TooLarge, "pfm decode");
}

TEST(Decode, LimitsArePixelsAndDecodedBytes) {
    const int w = 64, h = 32;
    const Bytes exr = encodeFloat("exr", w, h, gradient(w, h));
    probe::DecodeOptions options;
    options.limits.maxPixels = std::uint64_t(w * h);
    EXPECT_NO_THROW(probe::decodeImage(span(exr), options));
    options.limits.maxPixels = std::uint64_t(w * h - 1);
    expectError([&] { probe::decodeImage(span(exr), options); }, probe::ErrorKind::TooLarge, "maxPixels");
    options = {};
    options.limits.maxDecodedBytes = std::uint64_t(w * h * 12);
    EXPECT_NO_THROW(probe::decodeImage(span(exr), options));
    options.limits.maxDecodedBytes = std::uint64_t(w * h * 12 - 1);
    expectError([&] { probe::decodeImage(span(exr), options); }, probe::ErrorKind::TooLarge, "maxDecodedBytes");
}

TEST(Decode, ReadHeaderReadsOnlyTheHeader) {
    const Bytes hdr = encodeFloat("hdr", 64, 32, gradient(64, 32));
    const probe::ImageHeader h = probe::readHeader(span(hdr), {});
    EXPECT_EQ(h.width, 64);
    EXPECT_EQ(h.height, 32);
    EXPECT_EQ(h.channels, 3);
    EXPECT_EQ(h.format, "hdr");
    // The pixels truncated away: the header still reads, the image does not decode.
    const Bytes cut(hdr.begin(), hdr.begin() + std::ptrdiff_t(hdr.size() / 2));
    const probe::ImageHeader hc = probe::readHeader(span(cut), {});
    EXPECT_EQ(hc.width, 64);
    EXPECT_EQ(hc.height, 32);
    expectRefused(cut, "hdr without half its pixels", true);
}

// ---- Shape ----

TEST(Decode, SquareImageForcedToEquirectIsWrongShape) {
    const Bytes exr = encodeFloat("exr", 32, 32, gradient(32, 32));
    probe::ProbeOptions options;
    options.layout = probe::Layout::Equirect;
    expectError([&] { probe::analyzeProbe(span(exr), options); }, probe::ErrorKind::Unusable,
                "1:1 as equirect", "wrong_shape");
    options.layout.reset();  // auto: 1:1 is an angular map
    EXPECT_EQ(probe::analyzeProbe(span(exr), options).layout.layout, probe::Layout::Angular);
}

// ---- Non-finite and negative pixels ----

struct Planted {
    std::vector<float> rgb;
    std::vector<int> texels;  // indices of the planted texels
};

Planted plantNonFinite(int w, int h) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    Planted p{gradient(w, h), {3, 17, 40, 41, 100}};
    const float values[5][3] = {{nan, nan, nan}, {inf, inf, inf}, {-inf, -inf, -inf}, {nan, inf, nan},
                                {nan, nan, nan}};
    for (std::size_t i = 0; i < p.texels.size(); ++i)
        for (int ch = 0; ch < 3; ++ch) p.rgb[std::size_t(p.texels[i] * 3 + ch)] = values[i][ch];
    return p;
}

TEST(Decode, NonFinitePixelsAreRejectedWithTheirCount) {
    const Planted p = plantNonFinite(32, 16);
    const Bytes exr = encodeFloat("exr", 32, 16, p.rgb);
    const std::string message = expectError([&] { probe::decodeImage(span(exr), {}); },
                                            probe::ErrorKind::Unusable, "NaN/Inf", "non_finite_pixels");
    EXPECT_NE(message.find('5'), std::string::npos) << "the count 5 is not in: " << message;
    probe::ProbeOptions options;
    expectError([&] { probe::analyzeProbe(span(exr), options); }, probe::ErrorKind::Unusable,
                "NaN/Inf through analyzeProbe", "non_finite_pixels");
}

TEST(Decode, NonFiniteZeroIsAcceptedAndCounted) {
    const Planted p = plantNonFinite(32, 16);
    const Bytes exr = encodeFloat("exr", 32, 16, p.rgb);
    probe::DecodeOptions options;
    options.nonfinite = probe::NonFinitePolicy::Zero;
    const probe::Decoded d = probe::decodeImage(span(exr), options);
    EXPECT_EQ(d.counts.nonfinite, 5u);
    probe::ProbeOptions probeOptions;
    probeOptions.decode = options;
    const probe::ProbeResult r = probe::analyzeProbe(span(exr), probeOptions);
    EXPECT_EQ(r.stats.counts.nonfinite, 5u);
    for (const dvec3& c : r.radiance.L) EXPECT_TRUE(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z));
    ASSERT_EQ(d.image.rgb.size(), p.rgb.size());
    for (std::size_t i = 0; i < p.rgb.size(); ++i) {
        ASSERT_TRUE(std::isfinite(d.image.rgb[i])) << "value " << i;
        const bool planted = std::find(p.texels.begin(), p.texels.end(), int(i / 3)) != p.texels.end();
        if (!std::isfinite(p.rgb[i])) {
            EXPECT_EQ(d.image.rgb[i], 0.0f) << "value " << i;
        } else if (!planted) {
            EXPECT_EQ(d.image.rgb[i], p.rgb[i]) << "value " << i;
        }
    }
}

TEST(Decode, NegativePixelsAreCountedAndClampedOnRequest) {
    const int w = 16, h = 8;
    std::vector<float> rgb = gradient(w, h);
    const int negativeTexels[] = {0, 5, 6, 127};
    for (int t : negativeTexels) rgb[std::size_t(t * 3 + (t % 3))] = -0.75f;
    const Bytes exr = encodeFloat("exr", w, h, rgb);
    const probe::Decoded kept = probe::decodeImage(span(exr), {});
    EXPECT_EQ(kept.counts.negative, 4u);
    EXPECT_EQ(floats(kept.image), rgb);
    probe::DecodeOptions options;
    options.negative = probe::NegativePolicy::Clamp;
    const probe::Decoded clamped = probe::decodeImage(span(exr), options);
    EXPECT_EQ(clamped.counts.negative, 4u);
    for (std::size_t i = 0; i < rgb.size(); ++i)
        EXPECT_EQ(clamped.image.rgb[i], std::max(rgb[i], 0.0f)) << "value " << i;
}

// ---- Formats ----

double srgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

TEST(Decode, EightBitPngIsSrgbDecodedToLinear) {
    const std::vector<std::uint8_t> levels = {0, 1, 10, 11, 64, 128, 188, 254, 255};
    std::vector<std::uint8_t> rgb;
    for (std::uint8_t v : levels) rgb.insert(rgb.end(), {v, std::uint8_t(255 - v), v});
    const Bytes png = encode("png", int(levels.size()), 1, 3, OIIO::TypeDesc::UINT8, rgb.data());
    const probe::Decoded d = probe::decodeImage(span(png), {});
    EXPECT_EQ(d.header.format, "png");
    ASSERT_EQ(d.image.width, int(levels.size()));
    for (std::size_t i = 0; i < levels.size(); ++i) {
        EXPECT_NEAR(d.image.rgb[3 * i], srgbToLinear(levels[i] / 255.0), 1e-6) << int(levels[i]);
        EXPECT_NEAR(d.image.rgb[3 * i + 1], srgbToLinear((255 - levels[i]) / 255.0), 1e-6);
    }
}

TEST(Decode, SixteenBitPngIsSrgbDecodedToLinear) {
    const std::vector<std::uint16_t> levels = {0, 100, 2650, 2651, 20000, 40000, 65535};
    std::vector<std::uint16_t> rgb;
    for (std::uint16_t v : levels) rgb.insert(rgb.end(), {v, v, v});
    const Bytes png = encode("png", int(levels.size()), 1, 3, OIIO::TypeDesc::UINT16, rgb.data());
    const probe::Decoded d = probe::decodeImage(span(png), {});
    for (std::size_t i = 0; i < levels.size(); ++i)
        EXPECT_NEAR(d.image.rgb[3 * i + 2], srgbToLinear(levels[i] / 65535.0), 2e-6) << levels[i];
}

// Every 16-bit level, through the OpenImageIO library opened on first use: the floats of
// OpenImageIO's own read_image in this process, then decode.cpp's sRGB curve in float, bit for
// bit (the same floats as when the executables linked OpenImageIO themselves).
TEST(Decode, SixteenBitPngDecodesToOpenImageIOsFloatsThroughTheSrgbCurve) {
    const int w = 256, h = 256;
    std::vector<std::uint16_t> rgb;
    for (int i = 0; i < w * h; ++i)
        rgb.insert(rgb.end(), {std::uint16_t(i), std::uint16_t(65535 - i),
                               std::uint16_t((i * 7919) & 0xffff)});
    const Bytes png = encode("png", w, h, 3, OIIO::TypeDesc::UINT16, rgb.data());
    const probe::Decoded d = probe::decodeImage(span(png), {});
    ASSERT_EQ(d.header.format, "png");
    OIIO::Filesystem::IOMemReader memory(const_cast<std::uint8_t*>(png.data()), png.size());
    auto in = OIIO::ImageInput::open("memory.png", nullptr, &memory);
    ASSERT_TRUE(in);
    std::vector<float> want(std::size_t(w) * h * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, want.data()));
    for (float& c : want) c = c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
    ASSERT_EQ(d.image.rgb.size(), want.size());
    EXPECT_EQ(0, std::memcmp(d.image.rgb.data(), want.data(), want.size() * sizeof(float)));
}

TEST(Decode, RgbaPngKeepsTheColourOnly) {
    const std::uint8_t rgba[] = {255, 0, 128, 7, 0, 255, 0, 255};
    const Bytes png = encode("png", 2, 1, 4, OIIO::TypeDesc::UINT8, rgba);
    const probe::Decoded d = probe::decodeImage(span(png), {});
    ASSERT_EQ(d.image.rgb.size(), 6u);
    EXPECT_NEAR(d.image.rgb[0], 1.0, 1e-6);
    EXPECT_NEAR(d.image.rgb[1], 0.0, 1e-6);
    EXPECT_NEAR(d.image.rgb[2], srgbToLinear(128 / 255.0), 1e-6);
    EXPECT_NEAR(d.image.rgb[4], 1.0, 1e-6);
}

TEST(Decode, HalfFloatExrIsExact) {
    // Values exactly representable in half precision.
    const std::vector<float> values = {0.0f, 0.5f, 1.25f, 3.0f, 1024.0f, 65504.0f, 0.000061035156f, 7.75f, 0.1875f};
    const Bytes exr = encode("exr", 3, 1, 3, OIIO::TypeDesc::FLOAT, values.data(), OIIO::TypeDesc::HALF);
    const probe::Decoded d = probe::decodeImage(span(exr), {});
    EXPECT_EQ(d.header.format, "openexr");
    EXPECT_EQ(d.header.width, 3);
    EXPECT_EQ(d.header.height, 1);
    EXPECT_EQ(floats(d.image), values);
}

TEST(Decode, FloatExrRowsAreTopDown) {
    const std::vector<float> rgb = gradient(8, 4);
    const probe::Decoded d = probe::decodeImage(span(encodeFloat("exr", 8, 4, rgb)), {});
    EXPECT_EQ(d.image.width, 8);
    EXPECT_EQ(d.image.height, 4);
    EXPECT_EQ(floats(d.image), rgb);
}

TEST(Decode, RadianceHdrIsWithinRgbePrecision) {
    const std::vector<float> rgb = gradient(16, 8);
    const probe::Decoded d = probe::decodeImage(span(encodeFloat("hdr", 16, 8, rgb)), {});
    ASSERT_EQ(d.image.rgb.size(), rgb.size());
    for (std::size_t i = 0; i < rgb.size(); ++i)
        EXPECT_NEAR(d.image.rgb[i], rgb[i], 0.01 * 1.5) << i;  // 8-bit mantissa of the largest channel
}

// A colour PFM written by hand: "PF", the size, a negative scale for little-endian, then the
// rows bottom-up.
Bytes pfmBytes(int w, int h, const std::vector<float>& rgb) {
    const std::string header = "PF\n" + std::to_string(w) + " " + std::to_string(h) + "\n-1.0\n";
    Bytes bytes(header.begin(), header.end());
    for (int y = h - 1; y >= 0; --y)
        for (int i = 0; i < 3 * w; ++i) {
            const std::uint32_t u = std::bit_cast<std::uint32_t>(rgb[std::size_t(3 * w * y + i)]);
            for (int b = 0; b < 4; ++b) bytes.push_back(std::uint8_t((u >> (8 * b)) & 0xffu));
        }
    return bytes;
}

TEST(Decode, PfmRowsAreTopDown) {
    // PFM stores its rows bottom-up; the decoded image is top-down like every other.
    const std::vector<float> rgb = gradient(8, 4);
    const Bytes pfm = pfmBytes(8, 4, rgb);
    const probe::Decoded d = probe::decodeImage(span(pfm), {});
    EXPECT_EQ(d.image.width, 8);
    EXPECT_EQ(d.image.height, 4);
    EXPECT_EQ(floats(d.image), rgb);
}

TEST(Decode, FloatTiffIsLinearAndSixteenBitTiffIsSrgb) {
    const std::vector<float> rgb = gradient(8, 4);
    const probe::Decoded f = probe::decodeImage(span(encodeFloat("tiff", 8, 4, rgb)), {});
    EXPECT_EQ(f.header.format, "tiff");
    EXPECT_EQ(floats(f.image), rgb);
    const std::vector<std::uint16_t> levels = {0, 2650, 2651, 30000, 65535, 12345};
    const Bytes tiff = encode("tiff", 2, 1, 3, OIIO::TypeDesc::UINT16, levels.data());
    const probe::Decoded i = probe::decodeImage(span(tiff), {});
    for (std::size_t k = 0; k < levels.size(); ++k)
        EXPECT_NEAR(i.image.rgb[k], srgbToLinear(levels[k] / 65535.0), 2e-6) << levels[k];
}

TEST(Decode, JpegIsSrgbDecodedToLinear) {
    // A flat colour survives JPEG within a level or two.
    std::vector<std::uint8_t> rgb;
    for (int t = 0; t < 16 * 16; ++t) rgb.insert(rgb.end(), {200, 128, 40});
    const Bytes jpeg = encode("jpg", 16, 16, 3, OIIO::TypeDesc::UINT8, rgb.data());
    const probe::Decoded d = probe::decodeImage(span(jpeg), {});
    EXPECT_EQ(d.image.width, 16);
    const double levels[3] = {200, 128, 40};
    for (int ch = 0; ch < 3; ++ch) {
        const float got = d.image.texel(8, 8)[ch];
        EXPECT_GE(got, srgbToLinear((levels[ch] - 2.5) / 255.0)) << ch;
        EXPECT_LE(got, srgbToLinear((levels[ch] + 2.5) / 255.0)) << ch;
    }
}

// ---- Through the whole pipeline ----

TEST(AnalyzeProbe, ReportsTheShapeTheGuessAndTheCounts) {
    const int w = 64, h = 32;
    std::vector<float> rgb = gradient(w, h);
    rgb[0] = -1.0f;
    rgb[3 * 100 + 2] = -0.5f;
    const Bytes exr = encodeFloat("exr", w, h, rgb);
    probe::ProbeOptions options;
    const probe::ProbeResult r = probe::analyzeProbe(span(exr), options);
    EXPECT_EQ(r.layout.layout, probe::Layout::Equirect);
    EXPECT_TRUE(r.layout.guessed);
    EXPECT_EQ(r.width, w);
    EXPECT_EQ(r.height, h);
    EXPECT_EQ(r.order, 2);
    EXPECT_EQ(r.frame, probe::Frame::ThreeJs);
    EXPECT_EQ(r.stats.counts.negative, 2u);
    EXPECT_NEAR(r.stats.solidAngleSum, 4.0 * probe_test::kPi, 1e-9);
    // The same pixels decoded and analysed directly give the same coefficients.
    probe::DecodeOptions decodeOptions;
    const probe::ProbeResult direct = probe::analyzeImage(probe::decodeImage(span(exr), decodeOptions).image, options);
    for (std::size_t k = 0; k < 9; ++k) EXPECT_EQ(r.radiance.L[k], direct.radiance.L[k]) << k;
}

TEST(AnalyzeFaces, RejectsFacesOfDifferentSizes) {
    const Bytes a = encodeFloat("exr", 8, 8, gradient(8, 8)), b = encodeFloat("exr", 4, 4, gradient(4, 4));
    const Bytes wide = encodeFloat("exr", 8, 4, gradient(8, 4));
    probe::ProbeOptions options;
    expectError([&] { probe::analyzeFaces({span(a), span(a), span(b), span(a), span(a), span(a)}, options); },
                probe::ErrorKind::Unusable, "faces of two sizes", "wrong_shape");
    expectError([&] { probe::analyzeFaces({span(wide), span(wide), span(wide), span(wide), span(wide), span(wide)}, options); },
                probe::ErrorKind::Unusable, "non-square faces", "wrong_shape");
    const Bytes junk = {1, 2, 3, 4};
    expectError([&] { probe::analyzeFaces({span(a), span(a), span(a), span(a), span(junk), span(a)}, options); },
                probe::ErrorKind::Undecodable, "one undecodable face");
    const probe::ProbeResult ok = probe::analyzeFaces({span(a), span(a), span(a), span(a), span(a), span(a)}, options);
    EXPECT_EQ(ok.layout.layout, probe::Layout::Faces);
    EXPECT_EQ(ok.width, 8);
    EXPECT_EQ(ok.height, 8);
}

// ---- Debevec's raw .float ----

Bytes rawFloat(const std::vector<float>& rgb, bool bigEndian) {
    Bytes bytes;
    for (float v : rgb) {
        const std::uint32_t u = std::bit_cast<std::uint32_t>(v);
        for (int i = 0; i < 4; ++i) {
            const int shift = bigEndian ? 8 * (3 - i) : 8 * i;
            bytes.push_back(std::uint8_t((u >> shift) & 0xffu));
        }
    }
    return bytes;
}

TEST(Decode, RawFloatInBothByteOrders) {
    const int n = 5;
    const std::vector<float> rgb = gradient(n, n);
    for (bool big : {true, false}) {
        probe::DecodeOptions options;
        options.raw = big ? probe::RawFloat::BigEndian : probe::RawFloat::LittleEndian;
        const probe::Decoded d = probe::decodeImage(span(rawFloat(rgb, big)), options);
        EXPECT_EQ(d.header.format, "float");
        EXPECT_EQ(d.image.width, n);
        EXPECT_EQ(d.image.height, n);
        EXPECT_EQ(floats(d.image), rgb) << (big ? "big" : "little") << "-endian";
        // The other byte order is a different image.
        options.raw = big ? probe::RawFloat::LittleEndian : probe::RawFloat::BigEndian;
        try {
            EXPECT_NE(floats(probe::decodeImage(span(rawFloat(rgb, big)), options).image), rgb);
        } catch (const probe::Error&) {
            // Byte-swapped floats may be non-finite: a rejection is fine too.
        }
    }
}

TEST(Decode, RawFloatThatIsNoSquareIsRejected) {
    probe::DecodeOptions options;
    options.raw = probe::RawFloat::LittleEndian;
    for (std::size_t floats : {std::size_t(0), std::size_t(3 * 6), std::size_t(3 * 25 + 1)}) {
        const Bytes bytes = rawFloat(std::vector<float>(floats, 1.0f), false);
        try {
            probe::decodeImage(span(bytes), options);
            ADD_FAILURE() << floats << " floats accepted";
        } catch (const probe::Error& e) {
            EXPECT_NE(int(e.kind()), int(probe::ErrorKind::Internal)) << e.what();
        }
    }
    Bytes odd = rawFloat(std::vector<float>(3 * 4, 1.0f), false);
    odd.push_back(0);  // not a whole number of floats
    EXPECT_THROW(probe::decodeImage(span(odd), options), probe::Error);
}

TEST(Decode, SharedRawFloatEqualsItsExr) {
    const std::string dir = probe_test::sharedProbesDir();
    if (dir.empty()) GTEST_SKIP() << "no shared probes folder at " << PROBE_SHARED_DIR << "/probes";
    probe::DecodeOptions options;
    options.raw = probe::RawFloat::LittleEndian;
    const probe::Decoded raw = probe::decodeImage(span(probe_test::readFileBytes(dir + "/debevec/grace_probe_250.float")), options);
    const probe::Decoded exr = probe::decodeImage(span(probe_test::readFileBytes(dir + "/debevec/grace_probe_250.exr")), {});
    ASSERT_EQ(raw.image.width, 250);
    ASSERT_EQ(raw.image.height, 250);
    ASSERT_EQ(exr.image.width, 250);
    double worst = 0.0, peak = 0.0;
    for (std::size_t i = 0; i < raw.image.rgb.size(); ++i) {
        worst = std::max(worst, double(std::abs(raw.image.rgb[i] - exr.image.rgb[i])) /
                                    std::max(1e-3, double(std::abs(raw.image.rgb[i]))));
        peak = std::max(peak, double(raw.image.rgb[i]));
    }
    EXPECT_LT(worst, 1e-3) << "relative difference of the .float and .exr pixels";  // half precision
    EXPECT_GT(peak, 1.0);
}

}  // namespace
