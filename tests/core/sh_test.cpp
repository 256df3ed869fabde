// The real SH basis of Ramamoorthi and Hanrahan (sh.h): the printed constants, the general
// construction up to kMaxOrder against an independent oracle, orthonormality by an exact
// quadrature, the addition theorem, parity and the sign convention (no Condon-Shortley phase).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "probe/sh.h"
#include "reference.h"

namespace {

using probe_test::dvec3;
using probe_test::kFourPi;

std::vector<double> evaluate(int order, dvec3 d) {
    std::vector<double> y(std::size_t(probe::coefficientCount(order)));
    probe::shEvaluate(order, d, y.data());
    return y;
}

TEST(ShIndex, FollowsThePaperConvention) {
    static_assert(probe::coefficientCount(0) == 1);
    static_assert(probe::coefficientCount(1) == 4);
    static_assert(probe::coefficientCount(2) == 9);
    static_assert(probe::kMaxCoefficients == (probe::kMaxOrder + 1) * (probe::kMaxOrder + 1));
    // k = l*l + l + m: L00 L1-1 L10 L11 L2-2 L2-1 L20 L21 L22.
    EXPECT_EQ(probe::shIndex(0, 0), 0);
    EXPECT_EQ(probe::shIndex(1, -1), 1);
    EXPECT_EQ(probe::shIndex(1, 0), 2);
    EXPECT_EQ(probe::shIndex(1, 1), 3);
    EXPECT_EQ(probe::shIndex(2, -2), 4);
    EXPECT_EQ(probe::shIndex(2, 0), 6);
    EXPECT_EQ(probe::shIndex(2, 2), 8);
    EXPECT_EQ(probe::shIndex(4, 4), 24);
}

TEST(ShNormalization, MatchesTheClosedFormForEveryOrder) {
    for (int l = 0; l <= probe::kMaxOrder; ++l)
        for (int m = -l; m <= l; ++m)
            EXPECT_NEAR(probe::shNormalization(l, m), probe_test::referenceNormalization(l, m),
                        1e-14)
                << "l=" << l << " m=" << m;
}

TEST(ShNormalization, GivesThePrintedConstants) {
    // The six-digit constants of the paper (and DESIGN.md).
    EXPECT_NEAR(probe::shNormalization(0, 0), 0.282095, 5e-7);
    EXPECT_NEAR(probe::shNormalization(1, 0), 0.488603, 5e-7);
    EXPECT_NEAR(probe::shNormalization(1, 1), 0.488603, 5e-7);
    EXPECT_NEAR(probe::shNormalization(2, 0), 0.630783, 5e-7);  // 0.315392 (3z^2-1) = K20 P20
}

TEST(ShEvaluate, OrderTwoEqualsThePrintedPolynomials) {
    for (const dvec3& d : probe_test::randomDirections(500, 1)) {
        const std::vector<double> y = evaluate(2, d);
        for (int k = 0; k < 9; ++k) {
            // Printed to six digits: |K - printed| <= 5e-7, and the polynomials are <= 2.
            EXPECT_NEAR(y[std::size_t(k)], probe_test::printedY(k, d), 1e-6) << "k=" << k;
        }
    }
}

TEST(ShEvaluate, OrderTwoEqualsTheExactClosedForms) {
    for (const dvec3& d : probe_test::randomDirections(500, 2)) {
        const std::vector<double> y = evaluate(2, d);
        const auto exact = probe_test::exactOrder2Basis(d);
        for (std::size_t k = 0; k < 9; ++k) EXPECT_NEAR(y[k], exact[k], 1e-14) << "k=" << k;
    }
}

TEST(ShEvaluate, HigherOrdersEqualTheTextbookConstruction) {
    for (const dvec3& d : probe_test::randomDirections(300, 3)) {
        const std::vector<double> y = evaluate(probe::kMaxOrder, d);
        for (int l = 0; l <= probe::kMaxOrder; ++l)
            for (int m = -l; m <= l; ++m)
                EXPECT_NEAR(y[std::size_t(probe::shIndex(l, m))], probe_test::referenceY(l, m, d),
                            1e-12)
                    << "l=" << l << " m=" << m;
    }
}

TEST(ShEvaluate, WritesExactlyCoefficientCountValues) {
    const dvec3 d = glm::normalize(dvec3(0.3, -0.5, 0.8));
    for (int order = 0; order <= probe::kMaxOrder; ++order) {
        const double sentinel = -12345.0;
        std::vector<double> y(std::size_t(probe::kMaxCoefficients + 4), sentinel);
        probe::shEvaluate(order, d, y.data());
        const int n = probe::coefficientCount(order);
        for (int k = 0; k < n; ++k) EXPECT_NE(y[std::size_t(k)], sentinel) << "order " << order;
        for (std::size_t k = std::size_t(n); k < y.size(); ++k)
            EXPECT_EQ(y[k], sentinel) << "order " << order << " wrote past its count at " << k;
    }
}

TEST(ShEvaluate, LowerOrdersArePrefixesOfHigherOnes) {
    for (const dvec3& d : probe_test::randomDirections(50, 4)) {
        const std::vector<double> all = evaluate(probe::kMaxOrder, d);
        for (int order = 0; order < probe::kMaxOrder; ++order) {
            const std::vector<double> y = evaluate(order, d);
            for (std::size_t k = 0; k < y.size(); ++k) EXPECT_EQ(y[k], all[k]);
        }
    }
}

// Orthonormality: integral over the sphere of Y_i Y_j = delta_ij. Gauss-Legendre in z (10
// nodes, exact to degree 19) times 20 uniform nodes in phi (exact to frequency 19) integrates
// every product of two harmonics of order <= 4 exactly, so the Gram matrix must be the identity
// to round-off.
TEST(ShEvaluate, IsOrthonormalByExactQuadrature) {
    const int n = probe::kMaxCoefficients;
    std::vector<double> gram(std::size_t(n * n), 0.0);
    for (const probe_test::SphereNode& node : probe_test::sphereQuadrature(10, 20)) {
        const std::vector<double> y = evaluate(probe::kMaxOrder, node.d);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                gram[std::size_t(i * n + j)] += y[std::size_t(i)] * y[std::size_t(j)] * node.w;
    }
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            EXPECT_NEAR(gram[std::size_t(i * n + j)], i == j ? 1.0 : 0.0, 1e-12)
                << "<Y" << i << ", Y" << j << ">";
}

// Addition theorem: sum_m Y_lm(d)^2 = (2l + 1)/(4 pi) for every direction, i.e. each band is
// a rotation-invariant subspace with the right normalisation.
TEST(ShEvaluate, SatisfiesTheAdditionTheorem) {
    for (const dvec3& d : probe_test::randomDirections(200, 5)) {
        const std::vector<double> y = evaluate(probe::kMaxOrder, d);
        for (int l = 0; l <= probe::kMaxOrder; ++l) {
            double sum = 0.0;
            for (int m = -l; m <= l; ++m) sum += std::pow(y[std::size_t(probe::shIndex(l, m))], 2);
            EXPECT_NEAR(sum, double(2 * l + 1) / kFourPi, 1e-13) << "l=" << l;
        }
    }
}

TEST(ShEvaluate, HasParityMinusOneToTheL) {
    for (const dvec3& d : probe_test::randomDirections(100, 6)) {
        const std::vector<double> y = evaluate(probe::kMaxOrder, d), yMinus = evaluate(probe::kMaxOrder, -d);
        for (int l = 0; l <= probe::kMaxOrder; ++l)
            for (int m = -l; m <= l; ++m) {
                const std::size_t k = std::size_t(probe::shIndex(l, m));
                EXPECT_NEAR(yMinus[k], (l % 2 == 0 ? 1.0 : -1.0) * y[k], 1e-13);
            }
    }
}

// Without the Condon-Shortley phase every sectoral Y_ll is +K (x + iy)^l's real part and
// Y_l-l its imaginary part: positive where that polynomial is positive.
TEST(ShEvaluate, HasNoCondonShortleyPhase) {
    const double k1 = std::sqrt(3.0 / kFourPi);
    EXPECT_NEAR(evaluate(1, {1, 0, 0})[3], k1, 1e-14);  // Y11 = +0.488603 x
    EXPECT_NEAR(evaluate(1, {0, 1, 0})[1], k1, 1e-14);  // Y1-1 = +0.488603 y
    EXPECT_NEAR(evaluate(1, {0, 0, 1})[2], k1, 1e-14);  // Y10 = +0.488603 z
    const dvec3 xy = glm::normalize(dvec3(1, 1, 0)), yz = glm::normalize(dvec3(0, 1, 1));
    const dvec3 xz = glm::normalize(dvec3(1, 0, 1));
    EXPECT_GT(evaluate(2, xy)[4], 0.5);   // Y2-2 = +1.092548 xy
    EXPECT_GT(evaluate(2, yz)[5], 0.5);   // Y2-1 = +1.092548 yz
    EXPECT_GT(evaluate(2, xz)[7], 0.5);   // Y21 = +1.092548 xz
    EXPECT_GT(evaluate(2, {1, 0, 0})[8], 0.5);  // Y22 = +0.546274 (x^2 - y^2)
    for (int l = 3; l <= probe::kMaxOrder; ++l) {
        // Re (x + iy)^l > 0 at +X; Im (x + iy)^l > 0 just after phi = 0.
        const dvec3 justPastX = glm::normalize(dvec3(1.0, 0.1 / double(l), 0.0));
        EXPECT_GT(evaluate(l, {1, 0, 0})[std::size_t(probe::shIndex(l, l))], 0.0) << "l=" << l;
        EXPECT_GT(evaluate(l, justPastX)[std::size_t(probe::shIndex(l, -l))], 0.0) << "l=" << l;
    }
}

}  // namespace
