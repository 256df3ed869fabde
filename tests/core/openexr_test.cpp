// Our OpenEXR reader (core/src/openexr.h, read by row blocks) against OpenImageIO, its oracle:
// every .exr of the shared probes and the fuzz corpus, and files made here with OpenEXR's own
// writer in every compression, half and float, RGB and RGBA, decode to the same floats bit for
// bit and analyse to the same document numbers, for 1, 2 and 3 threads. Files the reader must
// not take (tiles, several parts, an offset data window, decreasing y, luminance, other or
// layered channels, mixed or integer types, subsampling) are left to OpenImageIO; truncated
// and corrupted files are decoded or refused exactly as OpenImageIO does when asked directly.
#include "openexr.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfMultiPartOutputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfOutputPart.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfTiledOutputFile.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "image_input.h"
#include "openexr_blocks.h"
#include "reader_agreement.h"
#include "reference.h"

namespace {

using probe_test::Bytes;
using probe_test::decodeWith;
using probe_test::expectSameAnalysis;
using probe_test::expectSameOutcome;
using probe_test::Outcome;
using probe_test::span;

probe::DecodeOptions reader(probe::OpenExrReader r, int threads = 0) {
    probe::DecodeOptions o;
    o.openexr = r;
    o.threads = threads;
    return o;
}

// Whether our reader takes the file (its header walked, then read, as decodeImage does).
bool takenByOurExrReader(const Bytes& b) {
    try {
        probe::detail::walkExrHeader(span(b), {});
        return probe::detail::scanOpenExr(span(b)).has_value();
    } catch (const probe::Error&) {
        return false;
    }
}

// The whole image by our reader alone (nullopt: it does not take the file, or OpenEXR failed).
std::optional<probe::Decoded> decodeOpenExr(const Bytes& b, const probe::DecodeOptions& o) {
    const std::optional<probe::detail::RowBlockSource> source =
        probe::detail::openExrSource(span(b), o.limits);
    if (!source) return std::nullopt;
    try {
        return probe::detail::decodeBlocks(*source, o, source->header);
    } catch (const probe::detail::OpenExrFailure&) {
        return std::nullopt;
    }
}

// Our reader decodes it itself (does not hand it on after a failure) to OpenImageIO's bits.
void expectDecodedByUs(const Bytes& b, const std::string& what) {
    const Outcome oiio = decodeWith(b, reader(probe::OpenExrReader::OpenImageIO));
    ASSERT_TRUE(oiio.ok) << what << ": " << oiio.message;
    for (int threads : {1, 2, 3}) {
        const std::optional<probe::Decoded> d =
            decodeOpenExr(b, reader(probe::OpenExrReader::Fast, threads));
        ASSERT_TRUE(d.has_value()) << what << ": OpenEXR failed where OpenImageIO did not";
        probe_test::expectSameBits(*d, oiio.decoded, what + ", threads " + std::to_string(threads));
    }
}

// decodeImage through our reader and through OpenImageIO alone give the same outcome.
void expectExrAgrees(const Bytes& b, const std::string& what, const probe::DecodeOptions& base = {}) {
    probe::DecodeOptions oiio = base;
    oiio.openexr = probe::OpenExrReader::OpenImageIO;
    const Outcome want = decodeWith(b, oiio);
    for (int threads : {1, 2, 3}) {
        probe::DecodeOptions fast = base;
        fast.openexr = probe::OpenExrReader::Fast;
        fast.threads = threads;
        expectSameOutcome(decodeWith(b, fast), want, what + ", threads " + std::to_string(threads));
    }
}

// analyzeProbe through our reader (fused) and through OpenImageIO: the same numbers or the
// same refusal.
void expectSameAnalyses(const Bytes& b, const std::string& what, probe::ProbeOptions base = {}) {
    probe::ProbeOptions oiio = base;
    oiio.decode.openexr = probe::OpenExrReader::OpenImageIO;
    std::optional<probe::ProbeResult> want;
    std::string refusal;
    try {
        want = probe::analyzeProbe(span(b), oiio);
    } catch (const probe::Error& e) {
        refusal = std::string(e.code()) + ": " + e.what();
    }
    for (int threads : {1, 2, 3}) {
        probe::ProbeOptions fast = base;
        fast.decode.openexr = probe::OpenExrReader::Fast;
        fast.decode.threads = threads;
        const std::string at = what + ", threads " + std::to_string(threads);
        try {
            const probe::ProbeResult got = probe::analyzeProbe(span(b), fast);
            ASSERT_TRUE(want.has_value())
                << at << ": accepted what OpenImageIO refuses: " << refusal;
            expectSameAnalysis(got, *want, at);
        } catch (const probe::Error& e) {
            EXPECT_EQ(std::string(e.code()) + ": " + e.what(), refusal) << at;
        }
    }
}

std::vector<std::string> exrFiles() {
    std::vector<std::string> dirs = {std::string(PROBE_SOURCE_DIR) + "/web/probes",
                                     std::string(PROBE_SOURCE_DIR) + "/tests/fuzz/corpus/decode"};
    const std::string shared = probe_test::sharedProbesDir();
    if (!shared.empty()) dirs.push_back(shared);
    std::vector<std::string> files;
    for (const std::string& d : dirs) {
        if (!std::filesystem::is_directory(d)) continue;
        for (const auto& e : std::filesystem::recursive_directory_iterator(d))
            if (e.path().extension() == ".exr") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    return files;
}

// ---- Files made with OpenEXR's writer ----

class MemoryOut final : public Imf::OStream {
  public:
    MemoryOut() : Imf::OStream("memory.exr") {}
    void write(const char c[], int n) override {
        if (at_ + std::size_t(n) > bytes.size()) bytes.resize(at_ + std::size_t(n));
        std::memcpy(bytes.data() + at_, c, std::size_t(n));
        at_ += std::size_t(n);
    }
    std::uint64_t tellp() override { return at_; }
    void seekp(std::uint64_t pos) override { at_ = pos; }
    Bytes bytes;

  private:
    std::size_t at_ = 0;
};

// A value of every kind for channel c at (x, y): smooth, with negatives, zeros, large and
// tiny (subnormal in half) values.
float pixel(int x, int y, int c) {
    const int k = (x * 7 + y * 13 + c * 5) % 23;
    if (k == 0) return -0.25f * float(c + 1);
    if (k == 1) return 0.0f;
    if (k == 2) return 30000.0f + float(x);
    if (k == 3) return 3.0e-6f * float(y + 1);
    return 0.05f + float(x) / 64.0f + float(y) / 128.0f + 0.3f * float(c);
}

struct ExrFile {
    int width = 67, height = 35;
    Imf::Compression compression = Imf::PIZ_COMPRESSION;
    Imf::PixelType type = Imf::HALF;
    std::vector<std::string> channels{"R", "G", "B"};
    Imf::LineOrder order = Imf::INCREASING_Y;
    int x0 = 0, y0 = 0;                          // the data window's origin
    int tile = 0;                                // tiled with square tiles of this size
    int parts = 1;                               // parts of one image each
    int sampling = 1;                            // B subsampled by this in x and y
    Imf::PixelType gType = Imf::NUM_PIXELTYPES;  // G of another type
    float special = 0.0f;                        // written at (3, 2) in R when non-zero (NaN, Inf)
};

Bytes makeExr(const ExrFile& f) {
    const Imath::Box2i data({f.x0, f.y0}, {f.x0 + f.width - 1, f.y0 + f.height - 1});
    const Imath::Box2i display({0, 0}, {f.x0 + f.width - 1, f.y0 + f.height - 1});
    Imf::Header header(display, data);
    header.compression() = f.compression;
    header.lineOrder() = f.order;
    const std::size_t n = std::size_t(f.width) * std::size_t(f.height);
    std::vector<std::vector<float>> floats(f.channels.size(), std::vector<float>(n));
    std::vector<std::vector<half>> halves(f.channels.size(), std::vector<half>(n));
    std::vector<std::vector<unsigned>> uints(f.channels.size(), std::vector<unsigned>(n));
    Imf::FrameBuffer frame;
    for (std::size_t c = 0; c < f.channels.size(); ++c) {
        const std::string& name = f.channels[c];
        const Imf::PixelType type =
            name == "G" && f.gType != Imf::NUM_PIXELTYPES ? f.gType : f.type;
        const int s = name == "B" ? f.sampling : 1;
        header.channels().insert(name, Imf::Channel(type, s, s));
        for (int y = 0; y < f.height; ++y)
            for (int x = 0; x < f.width; ++x) {
                float v = name == "A" ? 0.5f + 0.25f * float(x % 2) : pixel(x, y, int(c % 3));
                if (name == "R" && x == 3 && y == 2 && f.special != 0.0f) v = f.special;
                const std::size_t i = std::size_t(y) * std::size_t(f.width) + std::size_t(x);
                floats[c][i] = v;
                halves[c][i] = half(v);
                // An unsigned channel has no NaN or infinity: 0 stands for them there.
                uints[c][i] = std::isfinite(v) ? unsigned(std::abs(v) * 100.0f) : 0u;
            }
        char* base;
        std::size_t size;
        if (type == Imf::HALF) {
            base = reinterpret_cast<char*>(halves[c].data());
            size = sizeof(half);
        } else if (type == Imf::FLOAT) {
            base = reinterpret_cast<char*>(floats[c].data());
            size = sizeof(float);
        } else {
            base = reinterpret_cast<char*>(uints[c].data());
            size = sizeof(unsigned);
        }
        const std::ptrdiff_t origin =
            (std::ptrdiff_t(f.y0) * f.width + f.x0) * std::ptrdiff_t(size);
        frame.insert(name,
                     Imf::Slice(type, base - origin, size, size * std::size_t(f.width), s, s));
    }
    MemoryOut out;
    if (f.tile > 0) {
        header.setTileDescription(Imf::TileDescription(unsigned(f.tile), unsigned(f.tile)));
        Imf::TiledOutputFile file(out, header);
        file.setFrameBuffer(frame);
        file.writeTiles(0, file.numXTiles() - 1, 0, file.numYTiles() - 1);
    } else if (f.parts > 1) {
        std::vector<Imf::Header> headers;
        for (int p = 0; p < f.parts; ++p) {
            Imf::Header h = header;
            h.setName("part" + std::to_string(p));
            h.setType(Imf::SCANLINEIMAGE);
            headers.push_back(h);
        }
        Imf::MultiPartOutputFile file(out, headers.data(), f.parts);
        for (int p = 0; p < f.parts; ++p) {
            Imf::OutputPart part(file, p);
            part.setFrameBuffer(frame);
            part.writePixels(f.height);
        }
    } else {
        Imf::OutputFile file(out, header);
        file.setFrameBuffer(frame);
        file.writePixels(f.height);
    }
    return out.bytes;
}

const std::vector<std::pair<Imf::Compression, const char*>> kCompressions = {
    {Imf::NO_COMPRESSION, "none"},   {Imf::RLE_COMPRESSION, "rle"},
    {Imf::ZIPS_COMPRESSION, "zips"}, {Imf::ZIP_COMPRESSION, "zip"},
    {Imf::PIZ_COMPRESSION, "piz"},   {Imf::PXR24_COMPRESSION, "pxr24"},
    {Imf::B44_COMPRESSION, "b44"},   {Imf::B44A_COMPRESSION, "b44a"},
    {Imf::DWAA_COMPRESSION, "dwaa"}, {Imf::DWAB_COMPRESSION, "dwab"}};

// ---- The real files ----

TEST(OpenExr, EveryProbeFileDecodesToOpenImageIOsBits) {
    const std::vector<std::string> files = exrFiles();
    if (probe_test::sharedProbesDir().empty())
        std::printf("note: no shared probes folder at %s/probes; fuzz corpus files only\n",
                    PROBE_SHARED_DIR);
    ASSERT_GE(files.size(), 3u);  // the fuzz corpus has four
    int ours = 0;
    for (const std::string& f : files) {
        const Bytes b = probe_test::readFileBytes(f);
        if (takenByOurExrReader(b)) {
            expectDecodedByUs(b, f);
            ++ours;
        }
        expectExrAgrees(b, f);
    }
    EXPECT_GE(ours, 1);
    std::printf("%d of %zu .exr files read by our reader, the others by OpenImageIO\n", ours,
                files.size());
}

TEST(OpenExr, EveryProbeFileAnalysesToTheSameNumbersForEveryThreadCount) {
    for (const std::string& f : exrFiles()) expectSameAnalyses(probe_test::readFileBytes(f), f);
}

// ---- Every compression, half and float, RGB and RGBA ----

TEST(OpenExr, EveryCompressionIsOursAndAgrees) {
    for (const auto& [compression, name] : kCompressions)
        for (Imf::PixelType type : {Imf::HALF, Imf::FLOAT})
            for (bool alpha : {false, true}) {
                ExrFile f;
                f.compression = compression;
                f.type = type;
                if (alpha) f.channels = {"R", "G", "B", "A"};
                const Bytes b = makeExr(f);
                const std::string what = std::string(name) +
                                         (type == Imf::HALF ? " half" : " float") +
                                         (alpha ? " RGBA" : " RGB");
                EXPECT_TRUE(takenByOurExrReader(b)) << what;
                expectDecodedByUs(b, what);
                expectExrAgrees(b, what);
            }
}

TEST(OpenExr, AnalysesOfEachCompressionAgree) {
    for (const auto& [compression, name] : kCompressions) {
        ExrFile f;
        f.compression = compression;
        f.width = 128;
        f.height = 64;
        expectSameAnalyses(makeExr(f), std::string(name) + " equirect");
        f.width = f.height = 48;
        expectSameAnalyses(makeExr(f), std::string(name) + " angular");
    }
    // A DWAB file taller than one chunk (256 rows) with a partial last chunk.
    ExrFile tall;
    tall.compression = Imf::DWAB_COMPRESSION;
    tall.width = 600;
    tall.height = 300;
    expectSameAnalyses(makeExr(tall), "dwab 600x300");
}

TEST(OpenExr, NonFiniteAndNegativePixelsFollowTheOptions) {
    for (float special :
         {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
        ExrFile f;
        f.special = special;
        f.width = 64;
        f.height = 32;
        const Bytes b = makeExr(f);
        const std::string what = std::isnan(special) ? "NaN" : "Inf";
        ASSERT_TRUE(takenByOurExrReader(b));
        expectExrAgrees(b, what + ", reject");  // refused, with OpenImageIO's count and words
        EXPECT_FALSE(decodeWith(b, reader(probe::OpenExrReader::Fast)).ok) << what;
        probe::DecodeOptions zero;
        zero.nonfinite = probe::NonFinitePolicy::Zero;
        zero.negative = probe::NegativePolicy::Clamp;
        expectExrAgrees(b, what + ", zero and clamp", zero);
        probe::ProbeOptions po;
        expectSameAnalyses(b, what + " analysis, reject", po);
        po.decode = zero;
        expectSameAnalyses(b, what + " analysis, zero", po);
    }
}

// ---- Files handed on to OpenImageIO ----

TEST(OpenExr, FilesOutsideTheReaderAreHandedOnAndAgree) {
    std::vector<std::pair<ExrFile, std::string>> cases;
    auto add = [&](const std::string& what, auto&& change) {
        ExrFile f;
        change(f);
        cases.emplace_back(f, what);
    };
    add("tiled", [](ExrFile& f) { f.tile = 16; });
    add("two parts", [](ExrFile& f) { f.parts = 2; });
    add("data window at (5, 3)", [](ExrFile& f) { f.x0 = 5, f.y0 = 3; });
    add("decreasing y", [](ExrFile& f) { f.order = Imf::DECREASING_Y; });
    add("luminance Y", [](ExrFile& f) { f.channels = {"Y"}; });
    add("R G B Z", [](ExrFile& f) { f.channels = {"R", "G", "B", "Z"}; });
    add("layered diffuse.R G B", [](ExrFile& f) {
        f.channels = {"diffuse.R", "diffuse.G", "diffuse.B"};
    });
    add("G float, R B half", [](ExrFile& f) { f.gType = Imf::FLOAT; });
    add("unsigned int", [](ExrFile& f) { f.type = Imf::UINT; });
    add("B subsampled 2x2", [](ExrFile& f) {
        f.sampling = 2;
        f.width = 64;
        f.height = 32;
    });
    for (const auto& [f, what] : cases) {
        const Bytes b = makeExr(f);
        EXPECT_FALSE(takenByOurExrReader(b)) << what;
        expectExrAgrees(b, what);
        expectSameAnalyses(b, what);
    }
}

// ---- Truncated and corrupted files ----

// The first byte of the pixel data: after the header and the chunk offset table.
std::size_t firstChunk(const Bytes& b, int chunks) {
    // The header ends with an empty attribute name (a zero byte after the last attribute);
    // find it by walking attributes from byte 8.
    std::size_t at = 8;
    for (;;) {
        if (b[at] == 0) break;
        while (b[at] != 0) ++at;  // name
        ++at;
        while (b[at] != 0) ++at;  // type
        ++at;
        std::int32_t size;
        std::memcpy(&size, &b[at], 4);
        at += 4 + std::size_t(size);
    }
    return at + 1 + 8 * std::size_t(chunks);
}

TEST(OpenExr, TruncatedFilesAreRefusedAsOpenImageIORefusesThem) {
    for (Imf::Compression c :
         {Imf::NO_COMPRESSION, Imf::ZIP_COMPRESSION, Imf::PIZ_COMPRESSION, Imf::DWAB_COMPRESSION}) {
        ExrFile f;
        f.compression = c;
        f.width = 128;
        f.height = 64;
        const Bytes good = makeExr(f);
        const int rows = c == Imf::NO_COMPRESSION    ? 1
                         : c == Imf::ZIP_COMPRESSION ? 16
                         : c == Imf::PIZ_COMPRESSION ? 32
                                                     : 256;
        const std::size_t data = firstChunk(good, (f.height + rows - 1) / rows);
        for (std::size_t n :
             {good.size() - 1, good.size() / 2 + 7, data + 10, data - 4, data / 2}) {
            const Bytes b(good.begin(), good.begin() + std::ptrdiff_t(n));
            const std::string what = "compression " + std::to_string(int(c)) + ", truncated to " +
                                     std::to_string(n) + " of " + std::to_string(good.size());
            expectExrAgrees(b, what);
            expectSameAnalyses(b, what);
            EXPECT_FALSE(decodeWith(b, reader(probe::OpenExrReader::Fast)).ok) << what;
        }
    }
}

TEST(OpenExr, CorruptedFilesAreNeverDecodedOtherwiseThanByOpenImageIO) {
    for (Imf::Compression c :
         {Imf::NO_COMPRESSION, Imf::RLE_COMPRESSION, Imf::ZIP_COMPRESSION, Imf::PIZ_COMPRESSION,
          Imf::B44_COMPRESSION, Imf::DWAA_COMPRESSION, Imf::DWAB_COMPRESSION}) {
        ExrFile f;
        f.compression = c;
        f.width = 128;
        f.height = 64;
        const Bytes good = makeExr(f);
        const int rows = c == Imf::NO_COMPRESSION || c == Imf::RLE_COMPRESSION ? 1
                         : c == Imf::ZIP_COMPRESSION                           ? 16
                         : c == Imf::DWAB_COMPRESSION                          ? 256
                                                                               : 32;
        const std::size_t table = firstChunk(good, (f.height + rows - 1) / rows) -
                                  8 * std::size_t((f.height + rows - 1) / rows);
        std::vector<std::pair<Bytes, std::string>> bad;
        for (double where : {0.3, 0.55, 0.8, 0.97}) {
            Bytes b = good;
            const std::size_t at = std::size_t(double(b.size()) * where);
            for (std::size_t i = at; i < at + 6 && i < b.size(); ++i) b[i] ^= 0x5a;
            bad.emplace_back(b, "bytes flipped at " + std::to_string(at));
        }
        {
            Bytes b = good;  // the first chunk's offset points past the end of the file
            const std::uint64_t past = b.size() + 1000;
            std::memcpy(&b[table], &past, 8);
            bad.emplace_back(b, "first chunk offset past the end");
        }
        {
            Bytes b = good;  // the last chunk's offset is zero
            std::memset(&b[table + 8 * std::size_t((f.height + rows - 1) / rows - 1)], 0, 8);
            bad.emplace_back(b, "last chunk offset zero");
        }
        {
            Bytes b = good;  // the first chunk claims a huge data size
            const std::size_t first = firstChunk(good, (f.height + rows - 1) / rows);
            const std::int32_t huge = 0x7ffffff0;
            std::memcpy(&b[first + 4], &huge, 4);
            bad.emplace_back(b, "first chunk claims 2 GB");
        }
        for (const auto& [b, what] : bad) {
            const std::string at = "compression " + std::to_string(int(c)) + ", " + what;
            expectExrAgrees(b, at);
            expectSameAnalyses(b, at);
        }
    }
}

// A tiled file whose tiles are far larger than its image is refused from its header, before
// OpenEXR allocates a tile: the fuzz corpus's 64 x 32 file declaring 15632 x 4096 tiles (it
// took 768 MB and 4 s of page faults for 1.3 kB).
TEST(OpenExr, HugeTilesAreRefusedFromTheHeader) {
    const std::string path =
        std::string(PROBE_SOURCE_DIR) + "/tests/fuzz/corpus/decode/tiled_huge_tiles.exr";
    std::ifstream in(path, std::ios::binary);
    const Bytes b((std::istreambuf_iterator<char>(in)), {});
    ASSERT_FALSE(b.empty()) << path;
    for (probe::OpenExrReader r : {probe::OpenExrReader::Fast, probe::OpenExrReader::OpenImageIO}) {
        const Outcome got = decodeWith(b, reader(r));
        EXPECT_FALSE(got.ok);
        EXPECT_EQ(got.code, "too_many_pixels");
        EXPECT_NE(got.message.find("a tile of the image is 15632x4096"), std::string::npos)
            << got.message;
    }
}

// An RLE scanline whose data expands to fewer bytes than the scanline holds is refused with its
// numbers from the header walk, by both readers, in decoding and in analysis, at every thread
// count: the fuzz corpus's 16x4 half RLE
// file with one repeat count lowered from 7 to 1 (scanline 1 then expands to 90 of its 96
// bytes; OpenEXR gave its last three red values from whatever its buffer held). The file as
// written decodes to OpenImageIO's bits.
TEST(OpenExr, RleScanlinesThatExpandToTheWrongSizeAreRefused) {
    const std::string path =
        std::string(PROBE_SOURCE_DIR) + "/tests/fuzz/corpus/decode/tiny_rle.exr";
    std::ifstream in(path, std::ios::binary);
    const Bytes good((std::istreambuf_iterator<char>(in)), {});
    ASSERT_GT(good.size(), 752u) << path;
    expectDecodedByUs(good, "tiny_rle.exr");
    Bytes damaged = good;
    ASSERT_EQ(damaged[752], 6) << "the repeat count this test lowers";
    damaged[752] = 0;
    const std::string words =
        "the image could not be decoded (truncated or corrupt): OpenEXR RLE data of scanline 1 "
        "expands to 90 bytes, not 96";
    for (int threads : {1, 2, 3}) {
        for (probe::OpenExrReader r :
             {probe::OpenExrReader::Fast, probe::OpenExrReader::OpenImageIO}) {
            const Outcome got = decodeWith(damaged, reader(r, threads));
            EXPECT_FALSE(got.ok);
            EXPECT_EQ(got.code, "corrupt_image");
            EXPECT_EQ(got.message, words);
        }
        probe::ProbeOptions options;
        options.decode.threads = threads;
        try {
            probe::analyzeProbe(span(damaged), options);
            ADD_FAILURE() << "analysed a damaged RLE file";
        } catch (const probe::Error& e) {
            EXPECT_EQ(e.code(), std::string("corrupt_image"));
            EXPECT_EQ(std::string(e.what()), words);
        }
    }
}

}  // namespace
