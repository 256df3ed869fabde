// Our PFM reader (core/src/pfm.h) against OpenImageIO, its oracle: files of every usual form
// (RGB and grey, little- and big-endian, the spellings of the scale and the blanks writers
// use, negative, NaN and infinite texels) are taken by our reader and decode to OpenImageIO's
// floats bit for bit, and analyse to the same document numbers for several thread counts;
// files it must not guess at (a comment, another scale, bytes missing or left over) are left
// to OpenImageIO, which decodes or refuses them exactly as when asked directly.
#include "pfm.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "probe/decode.h"
#include "probe/probe.h"
#include "reader_agreement.h"

// A named namespace: in a unity build this file shares a translation unit with the other
// readers' tests, whose anonymous helpers have the same names.
namespace pfm_reader_test {

using probe_test::Bytes;
using probe_test::decodeWith;
using probe_test::span;

struct PfmFile {
    std::string header = "PF\n%W %H\n-1.0\n";  // %W, %H: the size
    int width = 8, height = 4;
    bool grey = false;
    bool bigEndian = false;
    bool specials = false;  // a negative, a NaN and an infinite texel
};

// The file's values: distinct per texel and channel, rows in file order (bottom-up).
Bytes makePfm(const PfmFile& f) {
    std::string header = f.header;
    header.replace(header.find("%W"), 2, std::to_string(f.width));
    header.replace(header.find("%H"), 2, std::to_string(f.height));
    Bytes b(header.begin(), header.end());
    const int channels = f.grey ? 1 : 3;
    const int n = f.width * f.height * channels;
    for (int i = 0; i < n; ++i) {
        float v = 0.001f * float(i * i % 977) + 0.37f * float(i % 7);
        if (f.specials && i == 1) v = -0.25f;
        if (f.specials && i == n / 2) v = std::numeric_limits<float>::quiet_NaN();
        if (f.specials && i == n - 2) v = std::numeric_limits<float>::infinity();
        std::uint32_t u = std::bit_cast<std::uint32_t>(v);
        if (f.bigEndian) u = __builtin_bswap32(u);
        for (int k = 0; k < 4; ++k) b.push_back(std::uint8_t(u >> (8 * k)));
    }
    return b;
}

probe::DecodeOptions reader(probe::PfmReader r, int threads = 0) {
    probe::DecodeOptions o;
    o.pfm = r;
    o.threads = threads;
    o.nonfinite = probe::NonFinitePolicy::Zero;
    return o;
}

// decodeImage through our reader and through OpenImageIO give the same outcome.
void expectAgrees(const Bytes& b, const std::string& what) {
    const probe_test::Outcome want = decodeWith(b, reader(probe::PfmReader::OpenImageIO));
    for (int threads : {1, 2, 3})
        probe_test::expectSameOutcome(decodeWith(b, reader(probe::PfmReader::Fast, threads)), want,
                                      what + ", threads " + std::to_string(threads));
}

std::vector<std::pair<PfmFile, std::string>> takenFiles() {
    std::vector<std::pair<PfmFile, std::string>> out;
    auto add = [&](const std::string& what, auto&& change) {
        PfmFile f;
        change(f);
        out.emplace_back(f, what);
    };
    add("RGB little-endian", [](PfmFile&) {});
    add("RGB big-endian", [](PfmFile& f) { f.header = "PF\n%W %H\n1.0\n", f.bigEndian = true; });
    add("grey little-endian", [](PfmFile& f) { f.header = "Pf\n%W %H\n-1.0\n", f.grey = true; });
    add("grey big-endian", [](PfmFile& f) {
        f.header = "Pf\n%W %H\n1\n", f.grey = true, f.bigEndian = true;
    });
    add("scale -1.000000", [](PfmFile& f) { f.header = "PF\n%W %H\n-1.000000\n"; });
    add("one line, spaces", [](PfmFile& f) { f.header = "PF %W %H -1 "; });
    add("size on two lines", [](PfmFile& f) { f.header = "PF\n%W\n%H\n-1.0\n"; });
    add("negative, NaN, infinite texels", [](PfmFile& f) { f.specials = true; });
    add("2:1 equirect 64 x 32", [](PfmFile& f) { f.width = 64, f.height = 32; });
    add("one texel", [](PfmFile& f) { f.width = 1, f.height = 1; });
    return out;
}

TEST(Pfm, UsualFilesAreOursAndDecodeToOpenImageIOsBits) {
    for (const auto& [f, what] : takenFiles()) {
        const Bytes b = makePfm(f);
        EXPECT_TRUE(probe::detail::takePfm(span(b), {}).has_value()) << what;
        const probe_test::Outcome oiio = decodeWith(b, reader(probe::PfmReader::OpenImageIO));
        ASSERT_TRUE(oiio.ok) << what << ": " << oiio.message;
        for (int threads : {1, 2, 3}) {
            const probe::DecodeOptions o = reader(probe::PfmReader::Fast, threads);
            const std::optional<probe::detail::PfmHeader> h = probe::detail::takePfm(span(b), o.limits);
            ASSERT_TRUE(h.has_value()) << what;
            const probe::detail::RowBlockSource source = probe::detail::pfmRowBlocks(span(b), *h);
            probe_test::expectSameBits(probe::detail::decodeBlocks(source, o, source.header),
                                       oiio.decoded, what);
        }
        expectAgrees(b, what);
    }
}

TEST(Pfm, RowsComeOutTopDownAndGreyFillsRgb) {
    PfmFile f;
    f.header = "Pf\n%W %H\n-1.0\n";
    f.grey = true;
    f.width = 2;
    f.height = 2;
    const Bytes b = makePfm(f);
    const probe::Decoded d = probe::decodeImage(span(b), reader(probe::PfmReader::Fast));
    // The file's first row is the image's bottom row.
    float first;
    std::memcpy(&first, b.data() + (b.size() - 16), 4);
    EXPECT_EQ(d.image.texel(0, 1)[0], first);
    EXPECT_EQ(d.image.texel(0, 1)[1], first);
    EXPECT_EQ(d.image.texel(0, 1)[2], first);
    EXPECT_EQ(d.header.format, "pnm");
    EXPECT_EQ(d.header.channels, 1);
}

TEST(Pfm, AnalysesAgreeWithOpenImageIOs) {
    for (const auto& [f, what] : takenFiles()) {
        if (f.specials || f.width != 2 * f.height) continue;
        const Bytes b = makePfm(f);
        probe::ProbeOptions oiio;
        oiio.decode.pfm = probe::PfmReader::OpenImageIO;
        const probe::ProbeResult want = probe::analyzeProbe(span(b), oiio);
        for (int threads : {1, 2, 3}) {
            probe::ProbeOptions fast;
            fast.decode.threads = threads;
            probe_test::expectSameAnalysis(probe::analyzeProbe(span(b), fast), want, what);
        }
    }
}

TEST(Pfm, FilesOutsideTheReaderGoToOpenImageIO) {
    std::vector<std::pair<Bytes, std::string>> cases;
    auto add = [&](const std::string& what, auto&& change) {
        PfmFile f;
        change(f);
        cases.emplace_back(makePfm(f), what);
    };
    add("a comment", [](PfmFile& f) { f.header = "PF\n# made here\n%W %H\n-1.0\n"; });
    add("scale -2", [](PfmFile& f) { f.header = "PF\n%W %H\n-2.0\n"; });
    add("scale 0.5 big-endian", [](PfmFile& f) {
        f.header = "PF\n%W %H\n0.5\n", f.bigEndian = true;
    });
    add("CR LF after the scale", [](PfmFile& f) { f.header = "PF\r\n%W %H\r\n-1.0\r\n"; });
    Bytes cut = makePfm({});
    cut.resize(cut.size() - 5);
    cases.emplace_back(cut, "five bytes missing");
    Bytes longer = makePfm({});
    longer.push_back(0);
    cases.emplace_back(longer, "one byte left over");
    for (const auto& [b, what] : cases) {
        EXPECT_FALSE(probe::detail::takePfm(span(b), {}).has_value()) << what;
        expectAgrees(b, what);
    }
}

TEST(Pfm, SizeOverTheLimitsIsRefusedFromTheHeader) {
    const std::string header = "PF\n100000 100000\n-1.0\n";
    const Bytes b(header.begin(), header.end());
    EXPECT_THROW(probe::detail::takePfm(span(b), {}), probe::Error);
    try {
        probe::decodeImage(span(b), {});
        ADD_FAILURE() << "decoded";
    } catch (const probe::Error& e) {
        EXPECT_EQ(e.kind(), probe::ErrorKind::TooLarge);
    }
}

}  // namespace pfm_reader_test
