// Our Radiance reader (core/src/radiance.h) against OpenImageIO, its oracle: every .hdr of
// the shared probes, the web gallery and the fuzz corpus decodes to the same floats bit for
// bit and analyses to the same document numbers, for several thread counts; files made here with
// each scanline kind (run-length encoded, flat, flat because narrow) are taken by our reader
// and agree; files it must not guess at (a corrupted run, a truncated file, mixed scanline
// kinds, old-style run markers, another orientation, no FORMAT line) are left to OpenImageIO,
// which decodes or refuses them exactly as it does when asked directly.
#include "radiance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "probe/decode.h"
#include "probe/error.h"
#include "probe/probe.h"
#include "reader_agreement.h"
#include "reference.h"

namespace {

using probe_test::Bytes;
using probe_test::decodeWith;
using probe_test::Outcome;
using probe_test::span;

probe::DecodeOptions reader(probe::RadianceReader r, int threads = 0) {
    probe::DecodeOptions o;
    o.radiance = r;
    o.threads = threads;
    return o;
}

bool takenByOurRadianceReader(const Bytes& b) {
    const auto header = probe::detail::readRadianceHeader(span(b));
    return header && probe::detail::scanRadiance(span(b), *header).has_value();
}

// Our reader (through decodeImage) and OpenImageIO alone give the same outcome.
void expectRadianceAgrees(const Bytes& b, const std::string& what) {
    const Outcome oiio = decodeWith(b, reader(probe::RadianceReader::OpenImageIO));
    for (int threads : {1, 3})
        probe_test::expectSameOutcome(decodeWith(b, reader(probe::RadianceReader::Fast, threads)),
                                      oiio, what + ", threads " + std::to_string(threads));
}

std::vector<std::string> hdrFiles() {
    std::vector<std::string> dirs = {std::string(PROBE_SOURCE_DIR) + "/web/probes",
                                     std::string(PROBE_SOURCE_DIR) + "/tests/fuzz/corpus/decode"};
    const std::string shared = probe_test::sharedProbesDir();
    if (!shared.empty()) dirs.push_back(shared);
    std::vector<std::string> files;
    for (const std::string& d : dirs) {
        if (!std::filesystem::is_directory(d)) continue;
        for (const auto& e : std::filesystem::recursive_directory_iterator(d))
            if (e.path().extension() == ".hdr") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    return files;
}

// ---- A small RGBE encoder for files of each scanline kind ----

struct Rgbe {
    std::uint8_t r, g, b, e;
};

// Pixels with runs (constant stretches) and literals; mantissas >= 128 (normalised RGBE).
std::vector<Rgbe> pixels(int w, int h) {
    std::vector<Rgbe> p;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const bool run = (x / 5) % 3 == 0;
            const int v = run ? y : x * 7 + y;
            p.push_back({std::uint8_t(128 + v % 128), std::uint8_t(128 + (v * 3) % 128),
                         std::uint8_t(128 + (v * 5) % 128), std::uint8_t(120 + (v % 17))});
        }
    return p;
}

Bytes header(int w, int h, const std::string& extra = "FORMAT=32-bit_rle_rgbe\n",
             const std::string& resolution = "") {
    const std::string text =
        "#?RADIANCE\n# made by radiance_test\n" + extra + "\n" +
        (resolution.empty() ? "-Y " + std::to_string(h) + " +X " + std::to_string(w) + "\n"
                            : resolution);
    return Bytes(text.begin(), text.end());
}

void appendFlat(Bytes& out, const Rgbe* row, int w) {
    for (int x = 0; x < w; ++x) out.insert(out.end(), {row[x].r, row[x].g, row[x].b, row[x].e});
}

// New-style RLE: 2 2 hi lo, then per channel runs (128 + n, value) of 3+ equal bytes and
// literals (n, n bytes).
void appendRle(Bytes& out, const Rgbe* row, int w) {
    out.insert(out.end(), {2, 2, std::uint8_t(w >> 8), std::uint8_t(w & 0xff)});
    for (int c = 0; c < 4; ++c) {
        auto at = [&](int x) {
            const Rgbe& p = row[x];
            return c == 0 ? p.r : c == 1 ? p.g : c == 2 ? p.b : p.e;
        };
        int x = 0;
        while (x < w) {
            int run = 1;
            while (x + run < w && run < 127 && at(x + run) == at(x)) ++run;
            if (run >= 3) {
                out.push_back(std::uint8_t(128 + run));
                out.push_back(at(x));
                x += run;
                continue;
            }
            int lit = 0;
            while (x + lit < w && lit < 128) {
                if (x + lit + 2 < w && at(x + lit) == at(x + lit + 1) &&
                    at(x + lit) == at(x + lit + 2))
                    break;
                ++lit;
            }
            out.push_back(std::uint8_t(lit));
            for (int i = 0; i < lit; ++i) out.push_back(at(x + i));
            x += lit;
        }
    }
}

enum class Kind { Rle, Flat };

Bytes radianceFile(int w, int h, Kind kind, const std::string& extra = "FORMAT=32-bit_rle_rgbe\n") {
    Bytes out = header(w, h, extra);
    const std::vector<Rgbe> p = pixels(w, h);
    for (int y = 0; y < h; ++y) {
        if (kind == Kind::Rle)
            appendRle(out, &p[std::size_t(y) * w], w);
        else
            appendFlat(out, &p[std::size_t(y) * w], w);
    }
    return out;
}

// ---- The real files ----

TEST(Radiance, EveryProbeFileDecodesToOpenImageIOsBits) {
    const std::vector<std::string> files = hdrFiles();
    if (probe_test::sharedProbesDir().empty())
        std::printf("note: no shared probes folder at %s/probes; web and corpus files only\n",
                    PROBE_SHARED_DIR);
    ASSERT_GE(files.size(), 5u);  // the web gallery has four, the fuzz corpus one
    for (const std::string& f : files) {
        const Bytes b = probe_test::readFileBytes(f);
        EXPECT_TRUE(takenByOurRadianceReader(b)) << f << " should be read by our reader, not handed on";
        expectRadianceAgrees(b, f);
    }
}

TEST(Radiance, EveryProbeFileAnalysesToTheSameNumbersForEveryThreadCount) {
    for (const std::string& f : hdrFiles()) {
        const Bytes b = probe_test::readFileBytes(f);
        probe::ProbeOptions oiio;
        oiio.decode = reader(probe::RadianceReader::OpenImageIO);
        probe::ProbeResult want;
        try {
            want = probe::analyzeProbe(span(b), oiio);
        } catch (const probe::Error& e) {
            continue;  // a shape no layout takes: decodeImage agreement is tested above
        }
        for (int threads : {1, 2, 3}) {
            probe::ProbeOptions fast;
            fast.decode = reader(probe::RadianceReader::Fast, threads);
            const probe::ProbeResult got = probe::analyzeProbe(span(b), fast);
            probe_test::expectSameAnalysis(got, want, f + ", threads " + std::to_string(threads));
        }
    }
}

// A file with a corrupt scanline that our reader hands on (found by fuzz-decode): OpenImageIO
// reads it band after band on every worker in turn, and whichever worker meets the bad band,
// every thread count refuses it with OpenImageIO's own words (never a waiting worker's).
TEST(Radiance, ACorruptFileIsRefusedWithOpenImageIOsWordsOnEveryThreadCount) {
    const Bytes b =
        probe_test::readFileBytes(std::string(PROBE_SOURCE_DIR) + "/tests/fixtures/corrupt_scanline_284.hdr");
    ASSERT_FALSE(b.empty());
    const probe_test::Outcome want = decodeWith(b, reader(probe::RadianceReader::OpenImageIO, 1));
    ASSERT_FALSE(want.ok);
    EXPECT_NE(want.message.find("bad scanline"), std::string::npos) << want.message;
    for (int round = 0; round < 20; ++round)
        for (int threads : {1, 2, 3})
            for (probe::RadianceReader r : {probe::RadianceReader::Fast, probe::RadianceReader::OpenImageIO})
                probe_test::expectSameOutcome(decodeWith(b, reader(r, threads)), want,
                                              "threads " + std::to_string(threads));
}

// ---- Each scanline kind ----

TEST(Radiance, RunLengthEncodedScanlinesAreOursAndAgree) {
    for (auto [w, h] :
         {std::pair{64, 32}, std::pair{130, 65}, std::pair{8, 4}, std::pair{300, 150}}) {
        const Bytes b = radianceFile(w, h, Kind::Rle);
        const std::string what = "rle " + std::to_string(w) + "x" + std::to_string(h);
        EXPECT_TRUE(takenByOurRadianceReader(b)) << what;
        expectRadianceAgrees(b, what);
    }
}

TEST(Radiance, FlatScanlinesAreOursAndAgree) {
    // 64 wide: flat though RLE is allowed; 4 wide: always flat (RLE needs 8 .. 32767).
    for (auto [w, h] : {std::pair{64, 32}, std::pair{4, 2}, std::pair{6, 3}}) {
        const Bytes b = radianceFile(w, h, Kind::Flat);
        const std::string what = "flat " + std::to_string(w) + "x" + std::to_string(h);
        EXPECT_TRUE(takenByOurRadianceReader(b)) << what;
        expectRadianceAgrees(b, what);
    }
}

// Every exponent, with three mantissas: OpenImageIO's factor is one ulp below 2^(e - 136) for
// some exponents (its table has 8 significant digits), and ours must be the same.
TEST(Radiance, EveryExponentConvertsAsOpenImageIOConvertsIt) {
    const int w = 16, h = 16;
    Bytes b = header(w, h);
    for (int e = 0; e < 256; ++e) b.insert(b.end(), {200, 42, 131, std::uint8_t(e)});
    EXPECT_TRUE(takenByOurRadianceReader(b));
    expectRadianceAgrees(b, "every exponent");
}

TEST(Radiance, HeaderLinesOpenImageIOIgnoresAreIgnored) {
    const Bytes b = radianceFile(64, 32, Kind::Rle,
                                 "GAMMA=1\nPRIMARIES=0 0 0 0 0 0 0 0\nFORMAT=32-bit_rle_rgbe\n"
                                 "EXPOSURE=          1.0000000000000\nSOFTWARE=test\n");
    EXPECT_TRUE(takenByOurRadianceReader(b));
    expectRadianceAgrees(b, "header lines");
}

// ---- Files handed on to OpenImageIO ----

// The first run-count byte of the red plane of scanline y of an RLE file from radianceFile.
std::size_t firstRunOf(const Bytes& b, int y) {
    const auto header = probe::detail::readRadianceHeader(span(b));
    const auto scan = probe::detail::scanRadiance(span(b), *header);
    return scan->offsets[y] + 4;
}

TEST(Radiance, CorruptedRunIsNeverDecodedSilentlyWrong) {
    const int w = 64, h = 32;
    const Bytes good = radianceFile(w, h, Kind::Rle);
    // A literal that claims more bytes than the scanline has; a run that overruns it; a zero
    // count; a scanline header with the wrong width.
    for (std::uint8_t bad : {std::uint8_t(100), std::uint8_t(128 + 100), std::uint8_t(0)}) {
        Bytes b = good;
        b[firstRunOf(b, h / 2)] = bad;
        const std::string what = "run count " + std::to_string(bad);
        EXPECT_FALSE(takenByOurRadianceReader(b)) << what;
        expectRadianceAgrees(b, what);
        EXPECT_FALSE(decodeWith(b, reader(probe::RadianceReader::Fast)).ok)
            << what << ": OpenImageIO refuses it, so do we";
    }
    Bytes b = good;
    b[firstRunOf(b, 3) - 1] = std::uint8_t(w - 1);  // scanline width low byte
    EXPECT_FALSE(takenByOurRadianceReader(b));
    expectRadianceAgrees(b, "wrong scanline width");
}

TEST(Radiance, TruncatedFilesAreHandedOnAndRefused) {
    for (Kind kind : {Kind::Rle, Kind::Flat}) {
        const Bytes good = radianceFile(64, 32, kind);
        for (std::size_t n : {good.size() / 2, good.size() - 1, std::size_t(60)}) {
            const Bytes b(good.begin(), good.begin() + std::ptrdiff_t(n));
            const std::string what = "truncated to " + std::to_string(n);
            EXPECT_FALSE(takenByOurRadianceReader(b)) << what;
            expectRadianceAgrees(b, what);
        }
    }
}

TEST(Radiance, AmbiguousFilesAreHandedOn) {
    const int w = 64, h = 32;
    const std::vector<Rgbe> p = pixels(w, h);
    // Mixed kinds: RLE, then flat scanlines.
    Bytes mixed = header(w, h);
    for (int y = 0; y < h; ++y) {
        if (y < h / 2)
            appendRle(mixed, &p[std::size_t(y) * w], w);
        else
            appendFlat(mixed, &p[std::size_t(y) * w], w);
    }
    // An old-style run marker (1, 1, 1, n) in a flat file.
    Bytes old = radianceFile(w, h, Kind::Flat);
    const std::size_t at = header(w, h).size() + 4 * 10;
    old[at] = old[at + 1] = old[at + 2] = 1;
    // Another orientation, and no FORMAT line.
    Bytes flipped = header(w, h, "FORMAT=32-bit_rle_rgbe\n",
                           "+Y " + std::to_string(h) + " +X " + std::to_string(w) + "\n");
    for (int y = 0; y < h; ++y) appendRle(flipped, &p[std::size_t(y) * w], w);
    const Bytes noFormat = radianceFile(w, h, Kind::Rle, "");
    for (const auto& [b, what] :
         {std::pair{mixed, "mixed kinds"}, std::pair{old, "old-style run"},
          std::pair{flipped, "+Y orientation"}, std::pair{noFormat, "no FORMAT line"}}) {
        EXPECT_FALSE(takenByOurRadianceReader(b)) << what;
        expectRadianceAgrees(b, what);
    }
}

TEST(Radiance, HeaderLimitsComeBeforeAnyScanline) {
    const Bytes b = header(100000, 100000);
    probe::DecodeOptions o = reader(probe::RadianceReader::Fast);
    try {
        probe::decodeImage(span(b), o);
        FAIL() << "a 10-gigapixel header was decoded";
    } catch (const probe::Error& e) {
        EXPECT_EQ(e.kind(), probe::ErrorKind::TooLarge);
        EXPECT_EQ(e.code(), "too_many_pixels");
    }
    expectRadianceAgrees(b, "10-gigapixel header");
}

}  // namespace
