// The paper's Table (Ramamoorthi and Hanrahan 2001, reproduced in probes/README.md) from
// Debevec's real probes: the six cube faces through analyzeFaces in the paper frame, after one
// least-squares scale per probe (the paper prints the coefficients scaled and every copy of a
// probe has its own exposure), agree with all 27 printed numbers within 1% of L00 (the README
// reports about 0.5% for a correct projection, signs included; measured here: Grace 0.52%,
// Eucalyptus Grove 0.31%, St. Peter's 0.23%). The strip files give exactly the cube's
// coefficients; the angular map of Grace Cathedral agrees with an independent projection and,
// as far as its data allows, with the cube (see that test).
// Skips, with a message, where ../shared/probes is absent (a user's fresh clone).
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bytes.h"
#include "probe/probe.h"
#include "reference.h"

namespace {

using probe_test::dvec3;
using probe_test::Bytes;

struct TableProbe {
    const char* name;  // folder prefix under probes/debevec
    std::array<dvec3, 9> L;
};

// probes/README.md, "Reference values", in index order k.
const TableProbe kTable[] = {
    {"grace",
     {{{.78908, .43710, .54161}, {.39499, .34989, .60488}, {-.33974, -.18236, -.26940},
       {-.29213, -.05562, .00944}, {-.11141, -.05090, -.12231}, {-.26240, -.22401, -.47479},
       {-.15570, -.09471, -.14733}, {.56014, .21444, .13915}, {.21205, -.05432, -.30374}}}},
    {"rnl",
     {{{.3783264, .4260425, .4504587}, {.2887813, .3586803, .4147053},
       {.0379030, .0295216, .0098567}, {-.1033028, -.1031690, -.0884924},
       {-.0621750, -.0554432, -.0396779}, {.0077820, -.0148312, -.0471301},
       {-.0935561, -.1254260, -.1525629}, {-.0572703, -.0502192, -.0363410},
       {.0203348, -.0044201, -.0452180}}}},
    {"stpeters",
     {{{.3623915, .2624130, .2326261}, {.1759130, .1436267, .1260569},
       {-.0247311, -.0101253, -.0010745}, {.0346500, .0223184, .0101350},
       {.0198140, .0144073, .0043987}, {-.0469596, -.0254485, -.0117786},
       {-.0898667, -.0760911, -.0740964}, {.0050194, .0038841, .0001374},
       {-.0818750, -.0321501, .0033399}}}},
};

std::string debevecDir() {
    const std::string probes = probe_test::sharedProbesDir();
    if (probes.empty()) return {};
    const std::string dir = probes + "/debevec";
    return std::filesystem::is_directory(dir) ? dir : std::string();
}

std::string skipMessage() {
    return std::string("the real probes are not here (") + PROBE_SHARED_DIR +
           "/probes/debevec is absent): the paper's Table cannot be checked";
}

probe::ProbeOptions paperOptions() {
    probe::ProbeOptions options;
    options.order = 2;
    options.frame = probe::Frame::Paper;
    return options;
}

std::vector<dvec3> analyzeCube(const std::string& dir, const std::string& name) {
    std::array<Bytes, 6> files;
    const char* faces[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    for (int i = 0; i < 6; ++i)
        files[std::size_t(i)] = probe_test::readFileBytes(dir + "/" + name + "_cube/" + faces[i] + ".exr");
    std::array<std::span<const std::uint8_t>, 6> spans;
    for (std::size_t i = 0; i < 6; ++i) spans[i] = {files[i].data(), files[i].size()};
    return probe::analyzeFaces(spans, paperOptions()).radiance.L;
}

std::vector<dvec3> analyzeFile(const std::string& path, probe::Layout expected) {
    const Bytes bytes = probe_test::readFileBytes(path);
    const probe::ProbeResult r = probe::analyzeProbe({bytes.data(), bytes.size()}, paperOptions());
    EXPECT_EQ(r.layout.layout, expected) << path;
    return r.radiance.L;
}

// The scale s minimising sum (s a_i - b_i)^2 over all 27 numbers: s = <a, b>/<a, a>.
double leastSquaresScale(const std::vector<dvec3>& a, const std::vector<dvec3>& b) {
    double ab = 0.0, aa = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k)
        for (int ch = 0; ch < 3; ++ch) {
            ab += a[k][ch] * b[k][ch];
            aa += a[k][ch] * a[k][ch];
        }
    return ab / aa;
}

// After the fit: the largest |s a_k - b_k| of a channel, as a fraction of that channel's b_00.
double worstDeviationOfL00(const std::vector<dvec3>& a, const std::vector<dvec3>& b, double s) {
    double worst = 0.0;
    for (std::size_t k = 0; k < b.size(); ++k)
        for (int ch = 0; ch < 3; ++ch)
            worst = std::max(worst, std::abs(s * a[k][ch] - b[k][ch]) / std::abs(b[0][ch]));
    return worst;
}

std::vector<dvec3> tableOf(const TableProbe& p) { return {p.L.begin(), p.L.end()}; }

TEST(PaperTable, CubeFacesReproduceAll27Numbers) {
    const std::string dir = debevecDir();
    if (dir.empty()) GTEST_SKIP() << skipMessage();
    for (const TableProbe& p : kTable) {
        const std::vector<dvec3> ours = analyzeCube(dir, p.name);
        const std::vector<dvec3> table = tableOf(p);
        const double s = leastSquaresScale(ours, table);
        const double worst = worstDeviationOfL00(ours, table, s);
        std::printf("%-9s scale %.6g, worst deviation %.3f%% of L00\n", p.name, s, 100.0 * worst);
        RecordProperty(std::string(p.name) + "_worst_percent_of_L00", std::to_string(100.0 * worst));
        EXPECT_GT(s, 0.0) << p.name;
        EXPECT_LE(worst, 0.01) << p.name << ": " << 100.0 * worst << "% of L00";
        for (std::size_t k = 0; k < 9; ++k)
            for (int ch = 0; ch < 3; ++ch)
                if (std::abs(table[k][ch]) > 0.03 * table[0][ch]) {  // signs, where they are clear
                    EXPECT_EQ(std::signbit(ours[k][ch]), std::signbit(table[k][ch]))
                        << p.name << " k=" << k << " channel " << ch;
                }
    }
}

// The strip files hold the same six faces side by side: the same texels with the same
// geometry, so the same sums up to the order of accumulation (1e-9 of L00 allows for a
// different summation order in double; half-float pixels are decoded identically).
TEST(PaperTable, StripFilesEqualTheirCubeFaces) {
    const std::string dir = debevecDir();
    if (dir.empty()) GTEST_SKIP() << skipMessage();
    for (const TableProbe& p : kTable) {
        const std::vector<dvec3> cube = analyzeCube(dir, p.name);
        const std::vector<dvec3> strip = analyzeFile(dir + "/" + p.name + "_strip.exr", probe::Layout::Strip);
        const double worst = worstDeviationOfL00(strip, cube, 1.0);
        std::printf("%-9s strip vs cube: %.3g of L00\n", p.name, worst);
        EXPECT_LE(worst, 1e-9) << p.name;
    }
}

// grace_probe_250 is a 250x250 downsample of the paper's own angular probe: a different copy
// from the DirectX cube, and not the 1000x1000 image the Table was computed from. Two checks:
//  1. The library's projection of this real map equals an independent projection written
//     here (support/reference.cpp geometry: Debevec's convention from probes/README.md, each
//     texel's integral of the basis), to the float lanes' 1e-6 of L00: the angular layout is
//     right on real data.
//  2. After one scale (exposure), it agrees with the cube and with the Table within 6% of L00.
//     Measured: 4.5% against the cube and 4.8% against the Table, the largest deviations in
//     L2-1 and L10 (e.g. red L2-1 -0.2295 here against -0.2624 in the Table), identical with
//     the independent projection of 1., so they are in the data (the downsampled copy), not in
//     the projection. The bound still catches every orientation slip: a mirrored x flips L11,
//     L2-2 and L21 (L21 alone moves by 140% of L00), a mirrored y flips L1-1 (100%), a centre
//     at -Z flips L10 (80%).
std::vector<dvec3> referenceAngularProjection(const probe::Image& image) {
    std::vector<dvec3> sum(9, dvec3(0.0));
    const int n = image.width;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::vector<double> basis = probe_test::referenceTexelBasis(probe::Layout::Angular, n, n, x, y, 2);
            const float* t = image.texel(x, y);
            for (std::size_t k = 0; k < basis.size(); ++k) sum[k] += dvec3(t[0], t[1], t[2]) * basis[k];
        }
    return sum;
}

TEST(PaperTable, GraceAngularMapAgreesWithTheCubeAndTheTable) {
    const std::string dir = debevecDir();
    if (dir.empty()) GTEST_SKIP() << skipMessage();
    const Bytes bytes = probe_test::readFileBytes(dir + "/grace_probe_250.exr");
    const std::vector<dvec3> angular = analyzeFile(dir + "/grace_probe_250.exr", probe::Layout::Angular);
    const probe::Decoded decoded = probe::decodeImage({bytes.data(), bytes.size()}, {});
    const std::vector<dvec3> reference = referenceAngularProjection(decoded.image);
    const double vsReference = worstDeviationOfL00(angular, reference, 1.0);
    EXPECT_LE(vsReference, 1e-6);

    const std::vector<dvec3> cube = analyzeCube(dir, "grace");
    const double vsCube = worstDeviationOfL00(angular, cube, leastSquaresScale(angular, cube));
    const std::vector<dvec3> table = tableOf(kTable[0]);
    const double vsTable = worstDeviationOfL00(angular, table, leastSquaresScale(angular, table));
    std::printf("grace angular: vs independent projection %.2g of L00; vs cube %.3f%%; vs Table %.3f%%\n",
                vsReference, 100.0 * vsCube, 100.0 * vsTable);
    EXPECT_LE(vsCube, 0.06);
    EXPECT_LE(vsTable, 0.06);
}

// The raw .float copy of the angular map (little-endian float32) gives the coefficients of the
// half-float .exr within half precision (a relative 2^-11 per pixel: 1e-3 of L00).
TEST(PaperTable, GraceRawFloatEqualsItsExr) {
    const std::string dir = debevecDir();
    if (dir.empty()) GTEST_SKIP() << skipMessage();
    const Bytes raw = probe_test::readFileBytes(dir + "/grace_probe_250.float");
    probe::ProbeOptions options = paperOptions();
    options.decode.raw = probe::RawFloat::LittleEndian;
    const std::vector<dvec3> fromRaw = probe::analyzeProbe({raw.data(), raw.size()}, options).radiance.L;
    const std::vector<dvec3> fromExr = analyzeFile(dir + "/grace_probe_250.exr", probe::Layout::Angular);
    EXPECT_LE(worstDeviationOfL00(fromRaw, fromExr, 1.0), 1e-3);
}

}  // namespace
