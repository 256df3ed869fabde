// Projection (projection.h, probe.h): analytic environments rendered by the test itself into
// every layout, compared with their exact SH coefficients; a single bright texel; the same
// smooth environment in all layouts; frames; faces assembled into a strip.
//
// What is honest here. The contract's estimator is L_lm = sum_i L_i times the integral of
// Y_lm over texel i (exact for the image as pixels, every layout): it is exact for a constant
// environment at any size; for anything else the image itself, a piecewise-constant copy of
// the environment, differs from it by a pixelisation error that falls as the texel size
// squared (the box filter of each texel: about l(l + 1) h^2/12 of band l). The test images hold
// what a perfect camera records, the texel average of L (2x2 sub-samples weighted by the exact
// Jacobian). So each case checks two things:
//  1. Against the mathematics: the coefficients of the continuous environment (closed forms, or
//     a high-order sphere quadrature), to 1e-4 relative to the largest coefficient of the
//     channel, 2e-4 for the band-limited environment (its l = 2 band pixelises most: measured
//     equirect 320x160 8.1e-5, angular 256 1.08e-4, mirror ball 768 4.8e-5, cube faces 80
//     1.06e-4). The l = 3, 4 bands of it vanish to 3e-4.
//  2. Against the estimator itself (discreteProjection): equirect from the independent geometry
//     of support/reference.cpp, the others by the library's per-texel oracle path, which the
//     reference checks texel by texel at tiny and odd sizes. The library's default path sums
//     float lanes over float tables (projection.h: ~1e-7 relative), so it must agree to 1e-6,
//     and the oracle to 1e-12. A slip of a single texel's weight among 10^5 shows up at 1e-5.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "probe/coefficients.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/probe.h"
#include "probe/projection.h"
#include "layout_cases.h"
#include "reference.h"

namespace {

using probe::Layout;
using probe_test::dvec3;
using probe_test::Environment;
using probe_test::describe;
using probe_test::kFourPi;
using probe_test::LayoutCase;
using probe_test::kPi;

// The resolutions of point 1 above.
std::vector<LayoutCase> accurateCases() {
    const int f = 80;
    return {{Layout::Equirect, 320, 160}, {Layout::Angular, 256, 256},
            {Layout::MirrorBall, 768, 768}, {Layout::Cross, 4 * f, 3 * f},
            {Layout::Cross, 3 * f, 4 * f},  {Layout::Strip, 6 * f, f},
            {Layout::Strip, f, 6 * f},      {Layout::Faces, 6 * f, f}};
}

// Small images for the exact checks.
std::vector<LayoutCase> smallCases() {
    return {{Layout::Equirect, 32, 16}, {Layout::Angular, 33, 33},  {Layout::MirrorBall, 32, 32},
            {Layout::Cross, 32, 24},    {Layout::Cross, 15, 20},    {Layout::Strip, 42, 7},
            {Layout::Strip, 8, 48},     {Layout::Faces, 36, 6}};
}

constexpr int kSubsamples = 2;

// The nine coefficients of the band-limited test environment, per channel (all non-zero, of
// mixed signs, of similar size, so no coefficient hides behind L00).
std::vector<dvec3> bandCoefficients() {
    return {{1.0, 0.8, 1.2},    {0.3, -0.4, 0.2},  {-0.5, 0.25, 0.35},
            {0.45, 0.3, -0.3},  {0.2, -0.35, 0.4}, {-0.3, 0.2, 0.25},
            {0.4, 0.3, -0.2},   {0.25, -0.45, 0.3}, {-0.35, 0.4, 0.2}};
}

Environment bandEnvironment(const std::vector<dvec3>& c) {
    return [c](dvec3 d) {
        const auto y = probe_test::exactOrder2Basis(d);
        dvec3 sum(0.0);
        for (std::size_t k = 0; k < 9; ++k) sum += c[k] * y[k];
        return sum;
    };
}

// A smooth environment that is no polynomial: a coloured lobe on a coloured floor.
Environment lobeEnvironment() {
    const dvec3 axis = glm::normalize(dvec3(0.3, 0.5, -0.8));
    return [axis](dvec3 d) {
        return dvec3(1.0, 0.5, 0.2) + dvec3(2.0, 3.0, 4.0) * std::exp(4.0 * (glm::dot(d, axis) - 1.0));
    };
}

probe::Image render(const LayoutCase& c, const Environment& L) {
    if (c.layout != Layout::Faces)
        return probe_test::renderEnvironment(c.layout, c.width, c.height, L, kSubsamples);
    // Faces: six square images rendered one by one, then assembled by the library.
    const probe::Image strip = probe_test::renderEnvironment(Layout::Strip, c.width, c.height, L, kSubsamples);
    std::array<probe::Image, 6> faces;
    for (int i = 0; i < 6; ++i) {
        faces[std::size_t(i)] = probe::Image(c.height, c.height);
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.height; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    faces[std::size_t(i)].texel(x, y)[ch] = strip.texel(i * c.height + x, y)[ch];
    }
    std::array<const probe::Image*, 6> pointers{};
    for (std::size_t i = 0; i < 6; ++i) pointers[i] = &faces[i];
    return probe::assembleFaces(pointers);
}

// max over k of |got_k - expected_k|, per channel, over max_k |expected_k|.
dvec3 relativeError(const std::vector<dvec3>& got, const std::vector<dvec3>& expected) {
    dvec3 err(0.0), scale(0.0);
    for (std::size_t k = 0; k < expected.size(); ++k) {
        err = glm::max(err, glm::abs(got[k] - expected[k]));
        scale = glm::max(scale, glm::abs(expected[k]));
    }
    return err / scale;
}

double worst(dvec3 v) { return std::max({v.x, v.y, v.z}); }

void expectCoefficients(const LayoutCase& c, const std::vector<dvec3>& got,
                        const std::vector<dvec3>& expected, double tolerance, const char* what) {
    ASSERT_EQ(got.size(), expected.size());
    const double e = worst(relativeError(got, expected));
    std::size_t worstK = 0;
    double worstDiff = 0.0;
    for (std::size_t k = 0; k < expected.size(); ++k)
        if (double d = glm::length(got[k] - expected[k]); d > worstDiff) {
            worstDiff = d;
            worstK = k;
        }
    std::printf("%-16s %-34s relative error %.2e (k=%zu), tolerance %.0e\n", describe(c).c_str(),
                what, e, worstK, tolerance);
    EXPECT_LE(e, tolerance) << describe(c) << " " << what << ": relative error " << e
                            << ", worst at k=" << worstK;
    for (std::size_t k = 0; k < expected.size(); ++k) {
        const dvec3 d = got[k] - expected[k];
        if (std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)}) > 1e-3)
            ADD_FAILURE() << describe(c) << " " << what << " k=" << k << " got (" << got[k].x
                          << ", " << got[k].y << ", " << got[k].z << ") expected ("
                          << expected[k].x << ", " << expected[k].y << ", " << expected[k].z << ")";
    }
}

// The library's slow path: each texel's integral of the basis computed texel by texel (no
// tables, no float lanes), double throughout.
probe::ProjectOptions oracleOptions(int order) {
    probe::ProjectOptions options;
    options.order = order;
    options.precision = probe::SumPrecision::Double;
    options.geometry = probe::GeometrySource::PerTexel;
    return options;
}

// The estimator of the contract, sum over texels of L_i times the integral of Y_lm over texel
// i: equirect from the independent geometry (referenceTexelBasis); the other layouts, whose
// reference integration is too slow at these sizes, by the library's per-texel oracle (the
// reference checks it texel by texel at small sizes: FastPathEqualsTheOracleAtTinyAndOddSizes
// and texel_integral_test.cpp).
std::vector<dvec3> discreteProjection(const probe::Image& image, Layout layout) {
    if (layout != Layout::Equirect) {
        const probe::Projection p = probe::project(image, layout, oracleOptions(2));
        return p.radiance.L;
    }
    std::vector<dvec3> sum(9, dvec3(0.0));
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const float* t = image.texel(x, y);
            const dvec3 radiance(t[0], t[1], t[2]);
            const std::vector<double> basis =
                probe_test::referenceTexelBasis(layout, image.width, image.height, x, y, 2);
            for (std::size_t k = 0; k < 9; ++k) sum[k] += radiance * basis[k];
        }
    return sum;
}

// The default (fast) path and the oracle path compute the same sum.
TEST(Projection, FastPathEqualsTheDoublePerTexelPath) {
    for (const LayoutCase& c : smallCases()) {
        const probe::Image image = render(c, lobeEnvironment());
        const probe::Projection fast = probe::project(image, c.layout, 4);
        const probe::Projection oracle = probe::project(image, c.layout, oracleOptions(4));
        expectCoefficients(c, fast.radiance.L, oracle.radiance.L, 1e-6, "fast vs oracle");
        EXPECT_NEAR(fast.stats.solidAngleSum, oracle.stats.solidAngleSum, 1e-9) << describe(c);
        EXPECT_EQ(fast.stats.texels, oracle.stats.texels) << describe(c);
    }
}

// Tiny and odd shapes, where the fast path's quadrant symmetry has a centre row and column.
std::vector<LayoutCase> oddAndTinyCases() {
    return probe_test::layoutCases({1, 2, 3, 7}, {1, 2, 3, 5, 8, 9, 31}, {1, 2, 3, 5, 8});
}

TEST(Projection, FastPathEqualsTheOracleAtTinyAndOddSizes) {
    for (const LayoutCase& c : oddAndTinyCases()) {
        const probe::Image image = probe_test::renderEnvironment(c.layout, c.width, c.height, lobeEnvironment(), 2);
        const probe::Projection fast = probe::project(image, c.layout, 4);
        const probe::Projection oracle = probe::project(image, c.layout, oracleOptions(4));
        expectCoefficients(c, fast.radiance.L, oracle.radiance.L, 1e-6, "fast vs oracle, tiny/odd");
        // And the oracle is the sum of the contract, with the independent geometry.
        std::vector<dvec3> expected(25, dvec3(0.0));
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) {
                const std::vector<double> basis =
                    probe_test::referenceTexelBasis(c.layout, c.width, c.height, x, y, 4);
                const float* t = image.texel(x, y);
                for (std::size_t k = 0; k < basis.size(); ++k) expected[k] += dvec3(t[0], t[1], t[2]) * basis[k];
            }
        expectCoefficients(c, oracle.radiance.L, expected, 1e-12, "oracle vs contract sum, tiny/odd");
        const probe::Image flat(c.width, c.height);
        probe::Image white = flat;
        std::fill(white.rgb.begin(), white.rgb.end(), 1.0f);
        EXPECT_NEAR(probe::project(white, c.layout, 2).radiance.L[0].x / (2.0 * std::sqrt(kPi)), 1.0, 1e-6)
            << describe(c);
    }
}

// ---- Constant, linear, band-limited environments in every layout ----

// White furnace: L00 = 2 sqrt(pi) L (= L Y00 4 pi), every other coefficient 0, E = pi L.
TEST(Projection, ConstantEnvironmentInEveryLayout) {
    const dvec3 radiance(2.5, 1.5, 0.5);
    std::vector<dvec3> expected(9, dvec3(0.0));
    expected[0] = 2.0 * std::sqrt(kPi) * radiance;
    for (const LayoutCase& c : accurateCases()) {
        const probe::Image image = render(c, [radiance](dvec3) { return radiance; });
        probe::ProbeOptions options;
        options.layout = c.layout;
        options.frame = probe::Frame::Paper;
        const probe::ProbeResult result = probe::analyzeImage(image, options);
        expectCoefficients(c, result.radiance.L, expected, 1e-4, "constant");
        // L00 alone is exact for a constant at any size (the weights sum to 4 pi): to the float
        // lanes' 1e-7 on the default path, to round-off on the double oracle path.
        EXPECT_NEAR(result.radiance.L[0].x / expected[0].x, 1.0, 1e-6) << describe(c);
        const probe::Projection oracle = probe::project(image, c.layout, oracleOptions(2));
        EXPECT_NEAR(oracle.radiance.L[0].x / expected[0].x, 1.0, 1e-12) << describe(c);
        for (const dvec3& n : probe_test::randomDirections(50, 21)) {
            const dvec3 e = probe::evaluateIrradiance(result.matrices, n);
            EXPECT_LE(worst(glm::abs(e - kPi * radiance) / (kPi * radiance)), 1e-4) << describe(c);
        }
        EXPECT_NEAR(result.stats.solidAngleSum / kFourPi, 1.0, 1e-9) << describe(c);
        EXPECT_LE(worst(glm::abs(result.stats.mean - radiance) / radiance), 1e-6) << describe(c);
        EXPECT_LE(worst(glm::abs(result.stats.max - radiance) / radiance), 1e-6) << describe(c);
        EXPECT_LE(worst(glm::abs(result.stats.min - radiance) / radiance), 1e-6) << describe(c);
    }
}

// L = 1 + x/2, 1 + y/2, 1 + z/2: L00 = 2 sqrt(pi); integral of x Y11 = sqrt(4 pi/3).
TEST(Projection, LinearEnvironmentsInEveryLayout) {
    const Environment linear = [](dvec3 d) { return dvec3(1.0) + 0.5 * d; };
    std::vector<dvec3> expected(9, dvec3(0.0));
    expected[0] = dvec3(2.0 * std::sqrt(kPi));
    const double l1 = 0.5 * std::sqrt(kFourPi / 3.0);
    expected[3].x = l1;  // red = x: L11
    expected[1].y = l1;  // green = y: L1-1
    expected[2].z = l1;  // blue = z: L10
    for (const LayoutCase& c : accurateCases()) {
        const probe::Image image = render(c, linear);
        const probe::Projection p = probe::project(image, c.layout, 2);
        expectCoefficients(c, p.radiance.L, expected, 1e-4, "linear");
        expectCoefficients(c, p.radiance.L, discreteProjection(image, c.layout), 1e-6, "linear (exact sum)");
    }
}

// L = sum_k c_k Y_k: L_k = c_k by orthonormality, and the l = 3, 4 bands vanish.
TEST(Projection, BandLimitedEnvironmentInEveryLayout) {
    const std::vector<dvec3> c9 = bandCoefficients();
    std::vector<dvec3> expected25 = c9;
    expected25.resize(25, dvec3(0.0));
    for (const LayoutCase& c : accurateCases()) {
        const probe::Image image = render(c, bandEnvironment(c9));
        const probe::Projection p = probe::project(image, c.layout, 4);
        ASSERT_EQ(p.radiance.order, 4);
        const std::vector<dvec3> first9(p.radiance.L.begin(), p.radiance.L.begin() + 9);
        expectCoefficients(c, first9, c9, 2e-4, "band-limited");
        expectCoefficients(c, p.radiance.L, expected25, 3e-4, "band-limited, l = 3, 4 vanish");
        const probe::Projection p2 = probe::project(image, c.layout, 2);
        expectCoefficients(c, p2.radiance.L, discreteProjection(image, c.layout), 1e-6,
                           "band-limited (exact sum)");
        for (std::size_t k = 0; k < 9; ++k)
            EXPECT_LT(glm::length(p2.radiance.L[k] - p.radiance.L[k]), 1e-6 * glm::length(c9[0]))
                << describe(c) << " order 2 vs 4, k=" << k;
    }
}

// ---- One bright texel ----

// Its coefficients are L times the texel's basis weights (referenceTexelBasis: equirect, the
// integral of Y_k over the texel; the others, Y_k(d) dOmega), from the independent geometry.
TEST(Projection, SingleBrightTexelGivesItsBasisTimesItsSolidAngle) {
    for (const LayoutCase& c : smallCases())
        for (const auto& [fx, fy] : {std::pair{0.5, 0.5}, std::pair{0.3, 0.7}, std::pair{0.55, 0.9}}) {
            const int x = int(fx * c.width), y = int(fy * c.height);
            const auto d = probe_test::referenceTexelDirection(c.layout, c.width, c.height, x, y);
            if (!d) continue;  // an empty cross cell
            const dvec3 radiance(3.0, 7.0, 11.0);
            probe::Image image(c.width, c.height);
            for (int ch = 0; ch < 3; ++ch) image.texel(x, y)[ch] = float(radiance[ch]);
            const probe::Projection p = probe::project(image, c.layout, 4);
            const std::vector<double> basis =
                probe_test::referenceTexelBasis(c.layout, c.width, c.height, x, y, 4);
            std::vector<dvec3> expected;
            for (double yk : basis) expected.push_back(radiance * yk);
            expectCoefficients(c, p.radiance.L, expected, 1e-6, "bright texel");
            const probe::Projection oracle = probe::project(image, c.layout, oracleOptions(4));
            expectCoefficients(c, oracle.radiance.L, expected, 1e-12, "bright texel (oracle path)");
            EXPECT_LT(probe_test::angleBetween(p.stats.peakDirection, *d), 1e-9) << describe(c);
            EXPECT_NEAR(p.stats.peakLuminance, 0.2126 * 3.0 + 0.7152 * 7.0 + 0.0722 * 11.0, 1e-5)
                << describe(c);
        }
}

// ---- The same smooth environment in every layout ----

TEST(Projection, EveryLayoutGivesTheSameCoefficientsForOneEnvironment) {
    const Environment lobe = lobeEnvironment();
    // The oracle: Gauss-Legendre 48 x 96 on the sphere, converged far below 1e-10 for this lobe.
    const std::vector<dvec3> truth = probe_test::projectByQuadrature(lobe, 2, 48, 96);
    std::vector<std::vector<dvec3>> all;
    for (const LayoutCase& c : accurateCases()) {
        const probe::Projection p = probe::project(render(c, lobe), c.layout, 2);
        expectCoefficients(c, p.radiance.L, truth, 1e-4, "lobe");
        all.push_back(p.radiance.L);
    }
    for (std::size_t i = 0; i < all.size(); ++i)
        for (std::size_t j = i + 1; j < all.size(); ++j)
            EXPECT_LE(worst(relativeError(all[i], all[j])), 2e-4)
                << describe(accurateCases()[i]) << " vs " << describe(accurateCases()[j]);
}

// Rotating the environment keeps the energy of every band, sum_m L_lm^2 (the bands are
// rotation-invariant subspaces). A lobe and its image under rotations that map the grid of
// no layout onto itself, in three layouts at modest size: agreement to 2e-4 of L00^2 (each
// projection's midpoint error, ~5e-5 per coefficient here, enters the energies about twice;
// measured 3e-5 to 4.3e-5).
TEST(Projection, RotationKeepsTheEnergyOfEveryBand) {
    auto lobeAround = [](dvec3 axis) {
        return [axis](dvec3 d) { return dvec3(1.0) + dvec3(4.0) * std::exp(5.0 * (glm::dot(d, axis) - 1.0)); };
    };
    const dvec3 axes[] = {glm::normalize(dvec3(0.2, 0.7, -0.4)), glm::normalize(dvec3(-0.7, 0.2, -0.4)),
                          glm::normalize(dvec3(0.6, -0.3, 0.74)), glm::normalize(dvec3(0.0, 0.0, 1.0))};
    for (const LayoutCase& c : {LayoutCase{Layout::Equirect, 256, 128}, LayoutCase{Layout::Angular, 256, 256},
                                LayoutCase{Layout::Cross, 256, 192}}) {
        std::vector<std::array<double, 5>> energies;
        for (const dvec3& axis : axes) {
            const probe::Projection p = probe::project(render(c, lobeAround(axis)), c.layout, 4);
            std::array<double, 5> band{};
            for (int l = 0; l <= 4; ++l)
                for (int m = -l; m <= l; ++m) band[std::size_t(l)] += std::pow(p.radiance.L[std::size_t(probe::shIndex(l, m))].x, 2);
            energies.push_back(band);
        }
        double worstDeviation = 0.0;
        for (std::size_t i = 1; i < energies.size(); ++i)
            for (std::size_t l = 0; l <= 4; ++l) {
                worstDeviation = std::max(worstDeviation, std::abs(energies[i][l] - energies[0][l]) / energies[0][0]);
                EXPECT_NEAR(energies[i][l], energies[0][l], 2e-4 * energies[0][0])
                    << describe(c) << " axis " << i << " band " << l;
            }
        std::printf("%-16s band energies agree to %.2e of L00^2\n", describe(c).c_str(), worstDeviation);
    }
}

// ---- Frames ----

TEST(Frame, NamesAndTheReflection) {
    EXPECT_EQ(probe::frameName(probe::Frame::Paper), "paper");
    EXPECT_EQ(probe::frameName(probe::Frame::ThreeJs), "threejs");
    EXPECT_EQ(probe::parseFrame("paper"), probe::Frame::Paper);
    EXPECT_EQ(probe::parseFrame("threejs"), probe::Frame::ThreeJs);
    EXPECT_EQ(probe::parseFrame("opengl"), std::nullopt);
    const dvec3 d(0.3, -0.4, 0.5);
    EXPECT_EQ(probe::fromPaperFrame(d, probe::Frame::Paper), d);
    EXPECT_EQ(probe::fromPaperFrame(d, probe::Frame::ThreeJs), dvec3(-0.3, -0.4, 0.5));
}

// threejs = paper with x negated, so the coefficients odd in x change sign: L11, L2-2, L21 at
// order 2 and their like at higher orders, i.e. L(d) expressed in the other frame is the same
// function: sum L'_k Y_k(R d) = sum L_k Y_k(d).
TEST(Frame, ToFrameNegatesTheCoefficientsOddInX) {
    probe::RadianceSH paper(4);
    for (std::size_t k = 0; k < paper.L.size(); ++k)
        paper.L[k] = dvec3(0.1 * double(k + 1), -0.05 * double(k), 0.3);
    const probe::RadianceSH three = probe::toFrame(paper, probe::Frame::ThreeJs);
    const probe::RadianceSH same = probe::toFrame(paper, probe::Frame::Paper);
    ASSERT_EQ(three.order, 4);
    for (std::size_t k = 0; k < 9; ++k) {
        const bool odd = k == 3 || k == 4 || k == 7;
        EXPECT_EQ(three.L[k], odd ? -paper.L[k] : paper.L[k]) << "k=" << k;
        EXPECT_EQ(same.L[k], paper.L[k]);
    }
    for (const dvec3& d : probe_test::randomDirections(100, 31)) {
        const dvec3 a = probe::evaluateRadiance(paper, d);
        const dvec3 b = probe::evaluateRadiance(three, probe::fromPaperFrame(d, probe::Frame::ThreeJs));
        EXPECT_LT(glm::length(a - b), 1e-12);
    }
}

// A lobe where three.js sees +X (the centre of an equirect image): positive L11 in threejs,
// negative in the paper frame, and the dominant direction in the result's frame.
TEST(Frame, AnalyzeImageReportsTheRequestedFrame) {
    const dvec3 threeJsX = probe::fromPaperFrame({1, 0, 0}, probe::Frame::ThreeJs);  // paper -X
    const Environment lobe = [threeJsX](dvec3 d) {
        return dvec3(0.1) + dvec3(5.0) * std::exp(8.0 * (glm::dot(d, threeJsX) - 1.0));
    };
    const probe::Image image = probe_test::renderEnvironment(Layout::Equirect, 128, 64, lobe, 2);
    // The brightest texels sit at the image centre.
    const float* centre = image.texel(64, 32);
    EXPECT_GT(centre[0], 4.0f);
    probe::ProbeOptions options;
    options.frame = probe::Frame::Paper;
    const probe::ProbeResult paper = probe::analyzeImage(image, options);
    options.frame = probe::Frame::ThreeJs;
    const probe::ProbeResult three = probe::analyzeImage(image, options);
    EXPECT_EQ(paper.layout.layout, Layout::Equirect);
    EXPECT_TRUE(paper.layout.guessed);
    EXPECT_EQ(three.frame, probe::Frame::ThreeJs);
    EXPECT_LT(paper.radiance.L[3].x, -0.1);
    EXPECT_GT(three.radiance.L[3].x, 0.1);
    for (std::size_t k = 0; k < 9; ++k) {
        const bool odd = k == 3 || k == 4 || k == 7;
        const double sign = odd ? -1.0 : 1.0;
        EXPECT_LT(glm::length(three.radiance.L[k] - sign * paper.radiance.L[k]), 1e-12) << k;
        EXPECT_LT(glm::length(three.irradiance.E[k] - sign * paper.irradiance.E[k]), 1e-12) << k;
    }
    EXPECT_GT(glm::dot(three.stats.dominantDirection, dvec3(1, 0, 0)), 0.99);
    EXPECT_GT(glm::dot(paper.stats.dominantDirection, dvec3(-1, 0, 0)), 0.99);
    EXPECT_GT(glm::dot(three.stats.peakDirection, dvec3(1, 0, 0)), 0.99);
    // The matrices in each frame light a normal given in that frame alike.
    for (const dvec3& n : probe_test::randomDirections(20, 32)) {
        const dvec3 ep = probe::evaluateIrradiance(paper.matrices, n);
        const dvec3 et = probe::evaluateIrradiance(three.matrices, probe::fromPaperFrame(n, probe::Frame::ThreeJs));
        EXPECT_LT(glm::length(ep - et), 1e-9 * glm::length(ep));
    }
}

// ---- Orders and options ----

TEST(Projection, OrdersZeroToMaxArePrefixesOfEachOther) {
    const LayoutCase c{Layout::Cross, 32, 24};
    const probe::Image image = render(c, lobeEnvironment());
    const probe::Projection top = probe::project(image, c.layout, probe::kMaxOrder);
    for (int order = 0; order <= probe::kMaxOrder; ++order) {
        const probe::Projection p = probe::project(image, c.layout, order);
        ASSERT_EQ(p.radiance.order, order);
        ASSERT_EQ(p.radiance.L.size(), std::size_t(probe::coefficientCount(order)));
        for (std::size_t k = 0; k < p.radiance.L.size(); ++k)
            EXPECT_LT(glm::length(p.radiance.L[k] - top.radiance.L[k]), 1e-12) << order << " " << k;
    }
}

TEST(Projection, ThreadCountDoesNotChangeTheResult) {
    const LayoutCase c{Layout::Equirect, 64, 32};
    const probe::Image image = render(c, lobeEnvironment());
    const probe::Projection one = probe::project(image, c.layout, 2, 1);
    for (int threads : {2, 3, 0}) {
        const probe::Projection p = probe::project(image, c.layout, 2, threads);
        for (std::size_t k = 0; k < 9; ++k) EXPECT_EQ(p.radiance.L[k], one.radiance.L[k]) << threads;
    }
}

TEST(AnalyzeImage, OrderOneHasFourCoefficientsAndMatchesOrderTwo) {
    const probe::Image image = render({Layout::Angular, 33, 33}, lobeEnvironment());
    probe::ProbeOptions options;
    options.order = 1;
    const probe::ProbeResult r1 = probe::analyzeImage(image, options);
    options.order = 2;
    const probe::ProbeResult r2 = probe::analyzeImage(image, options);
    EXPECT_EQ(r1.layout.layout, Layout::Angular);
    EXPECT_EQ(r1.width, 33);
    EXPECT_EQ(r1.height, 33);
    ASSERT_EQ(r1.radiance.L.size(), 4u);
    ASSERT_EQ(r2.radiance.L.size(), 9u);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_LT(glm::length(r1.radiance.L[k] - r2.radiance.L[k]), 1e-12);
}

// ---- Streaming ----

// Rows fed in blocks of any size give project()'s result bit for bit (projection.h).
TEST(Projector, StreamedRowsEqualTheWholeImage) {
    for (const LayoutCase& c : smallCases()) {
        const probe::Image image = render(c, lobeEnvironment());
        probe::ProjectOptions options;
        options.order = 2;
        const probe::Projection whole = probe::project(image, c.layout, options);
        for (int block : {1, 3, 8, c.height}) {
            probe::Projector projector(c.layout, c.width, c.height, options);
            for (int y = 0; y < c.height; y += block) {
                const int count = std::min(block, c.height - y);
                ASSERT_EQ(projector.nextRow(), y);
                projector.addRows(y, count, image.row(y));
            }
            const probe::Projection streamed = projector.finish();
            for (std::size_t k = 0; k < 9; ++k)
                EXPECT_EQ(streamed.radiance.L[k], whole.radiance.L[k]) << describe(c) << " block " << block;
            EXPECT_EQ(streamed.stats.solidAngleSum, whole.stats.solidAngleSum);
        }
    }
}

TEST(Projector, MissingRowsAreAnError) {
    probe::ProjectOptions options;
    probe::Projector projector(Layout::Equirect, 16, 8, options);
    const probe::Image image(16, 8);
    projector.addRows(0, 5, image.row(0));
    EXPECT_THROW(projector.finish(), probe::Error);
}

// ---- Faces ----

TEST(AssembleFaces, PutsTheSixFacesSideBySide) {
    const int f = 5;
    std::array<probe::Image, 6> faces;
    for (int i = 0; i < 6; ++i) {
        faces[std::size_t(i)] = probe::Image(f, f);
        for (int y = 0; y < f; ++y)
            for (int x = 0; x < f; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    faces[std::size_t(i)].texel(x, y)[ch] = float(100 * i + 10 * y + x) + 0.25f * float(ch);
    }
    std::array<const probe::Image*, 6> pointers{};
    for (std::size_t i = 0; i < 6; ++i) pointers[i] = &faces[i];
    const probe::Image strip = probe::assembleFaces(pointers);
    ASSERT_EQ(strip.width, 6 * f);
    ASSERT_EQ(strip.height, f);
    for (int i = 0; i < 6; ++i)
        for (int y = 0; y < f; ++y)
            for (int x = 0; x < f; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    ASSERT_EQ(strip.texel(i * f + x, y)[ch], faces[std::size_t(i)].texel(x, y)[ch]);
}

void expectAssembleRejected(const std::array<const probe::Image*, 6>& faces, const char* what) {
    try {
        probe::assembleFaces(faces);
        ADD_FAILURE() << what << " accepted";
    } catch (const probe::Error& e) {
        EXPECT_EQ(e.kind(), probe::ErrorKind::Unusable) << what;
        EXPECT_EQ(e.code(), "wrong_shape") << what;
    }
}

TEST(AssembleFaces, RejectsFacesOfDifferentOrNonSquareShapes) {
    const probe::Image square(4, 4), other(5, 5), wide(8, 4);
    expectAssembleRejected({&square, &square, &square, &other, &square, &square}, "a 5x5 among 4x4");
    expectAssembleRejected({&wide, &wide, &wide, &wide, &wide, &wide}, "8x4 faces");
}

}  // namespace
