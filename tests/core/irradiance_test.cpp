// Derived forms (irradiance.h): the cosine-lobe factors A_l (eq. 8-9), E_lm = A_l L_lm, the
// constants c1..c5 and the matrices of eq. 12, and E(n) both ways (eq. 11 and eq. 13).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "probe/coefficients.h"
#include "probe/irradiance.h"
#include "reference.h"

namespace {

using probe_test::dvec3;
using probe_test::kFourPi;
using probe_test::kPi;

// A_l of eq. 9, written out: A_0 = pi, A_1 = 2 pi/3, A_l = 0 for odd l > 1, and for even l
// A_l = 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2).
double referenceLobe(int l) {
    if (l == 0) return kPi;
    if (l == 1) return 2.0 * kPi / 3.0;
    if (l % 2 == 1) return 0.0;
    double factorial = 1.0, halfFactorial = 1.0;
    for (int i = 2; i <= l; ++i) factorial *= double(i);
    for (int i = 2; i <= l / 2; ++i) halfFactorial *= double(i);
    const double sign = (l / 2 - 1) % 2 == 0 ? 1.0 : -1.0;
    return 2.0 * kPi * sign / double((l + 2) * (l - 1)) * factorial /
           (std::pow(2.0, l) * halfFactorial * halfFactorial);
}

probe::RadianceSH someRadiance(int order, double seed) {
    probe::RadianceSH L(order);
    for (std::size_t k = 0; k < L.L.size(); ++k) {
        const double t = seed + 0.7 * double(k);
        L.L[k] = dvec3(std::sin(t), std::cos(1.3 * t), 0.5 * std::sin(2.1 * t + 0.4));
    }
    L.L[0] += dvec3(3.0);
    return L;
}

// E(n) = sum A_l L_lm Y_lm(n) with the independent basis (eq. 11).
dvec3 referenceIrradiance(const probe::RadianceSH& L, dvec3 n) {
    const std::vector<double> y = probe_test::referenceBasis(L.order, n);
    dvec3 e(0.0);
    for (int l = 0; l <= L.order; ++l)
        for (int m = -l; m <= l; ++m) {
            const std::size_t k = std::size_t(probe::shIndex(l, m));
            e += referenceLobe(l) * L.L[k] * y[k];
        }
    return e;
}

TEST(CosineLobe, MatchesEquationNine) {
    EXPECT_NEAR(probe::cosineLobe(0), kPi, 1e-15);
    EXPECT_NEAR(probe::cosineLobe(1), 2.0 * kPi / 3.0, 1e-15);
    EXPECT_NEAR(probe::cosineLobe(2), kPi / 4.0, 1e-15);
    EXPECT_NEAR(probe::cosineLobe(3), 0.0, 1e-15);
    EXPECT_NEAR(probe::cosineLobe(4), -kPi / 24.0, 1e-15);
    for (int l = 0; l <= probe::kMaxOrder; ++l)
        EXPECT_NEAR(probe::cosineLobe(l), referenceLobe(l), 1e-15) << "l=" << l;
}

// n^T M n with n = (x, y, z, 1) must equal sum A_l L_lm Y_lm(n) (eq. 11); matching the terms
// x^2 - y^2, xy (counted twice, M01 and M10), z^2, x (counted twice, M03 and M30) and 1, with
// Y22 = K22 (x^2 - y^2), Y2-2 = 2 K22 xy, Y20 = K20 (3 z^2 - 1), Y11 = K11 x, Y00 = K00:
// c1 = A2 K22, c2 = A1 K11 / 2, c3 = 3 A2 K20, c4 = A0 K00, c5 = A2 K20.
TEST(MatrixConstants, AreDerivedAndMatchThePrintedValues) {
    const probe::MatrixConstants c = probe::matrixConstants();
    const double k00 = std::sqrt(1.0 / kFourPi), k11 = std::sqrt(3.0 / kFourPi);
    const double k20 = std::sqrt(5.0 / (4.0 * kFourPi)), k22 = std::sqrt(15.0 / (4.0 * kFourPi));
    EXPECT_NEAR(c.c1, kPi / 4.0 * k22, 1e-15);
    EXPECT_NEAR(c.c2, 2.0 * kPi / 3.0 * k11 / 2.0, 1e-15);
    EXPECT_NEAR(c.c3, 3.0 * kPi / 4.0 * k20, 1e-15);
    EXPECT_NEAR(c.c4, kPi * k00, 1e-15);
    EXPECT_NEAR(c.c5, kPi / 4.0 * k20, 1e-15);
    // The printed six digits. The paper computed c_i from the rounded basis constants (e.g.
    // c2 = (pi/3) 0.488603 = 0.5116639, exactly 0.5116634; c3 = (3 pi/4) 0.315392 = 0.7431250,
    // exactly 0.7431239), so each printed c_i carries the rounding of its K as well as its own:
    // |c_i - printed| <= 5e-7 + f_i 5e-7, f_i the factor multiplying K.
    const double rounding = 5e-7;
    EXPECT_NEAR(c.c1, 0.429043, rounding + kPi / 4.0 * rounding);
    EXPECT_NEAR(c.c2, 0.511664, rounding + kPi / 3.0 * rounding);
    EXPECT_NEAR(c.c3, 0.743125, rounding + 3.0 * kPi / 4.0 * rounding);
    EXPECT_NEAR(c.c4, 0.886227, rounding + kPi * rounding);
    EXPECT_NEAR(c.c5, 0.247708, rounding + kPi / 4.0 * rounding);
}

TEST(Irradiance, IsTheLobeTimesTheRadiance) {
    for (int order : {0, 1, 2, 4}) {
        const probe::RadianceSH L = someRadiance(order, 0.3);
        const probe::IrradianceSH E = probe::irradiance(L);
        ASSERT_EQ(E.order, order);
        ASSERT_EQ(E.E.size(), L.L.size());
        for (int l = 0; l <= order; ++l)
            for (int m = -l; m <= l; ++m) {
                const std::size_t k = std::size_t(probe::shIndex(l, m));
                EXPECT_LT(glm::length(E.E[k] - referenceLobe(l) * L.L[k]), 1e-14) << "k=" << k;
            }
    }
}

// Eq. 12, entry by entry (glm is column-major: M[column][row]; M is symmetric).
TEST(IrradianceMatrices, HaveTheEntriesOfEquationTwelve) {
    const probe::RadianceSH L = someRadiance(2, 1.1);
    const probe::IrradianceMatrices M = probe::irradianceMatrices(L);
    const probe::MatrixConstants c = probe::matrixConstants();
    const glm::dmat4* channels[3] = {&M.r, &M.g, &M.b};
    for (int ch = 0; ch < 3; ++ch) {
        const glm::dmat4& m = *channels[ch];
        auto Lk = [&](int l, int mm) { return L.L[std::size_t(probe::shIndex(l, mm))][ch]; };
        const double expected[4][4] = {
            {c.c1 * Lk(2, 2), c.c1 * Lk(2, -2), c.c1 * Lk(2, 1), c.c2 * Lk(1, 1)},
            {c.c1 * Lk(2, -2), -c.c1 * Lk(2, 2), c.c1 * Lk(2, -1), c.c2 * Lk(1, -1)},
            {c.c1 * Lk(2, 1), c.c1 * Lk(2, -1), c.c3 * Lk(2, 0), c.c2 * Lk(1, 0)},
            {c.c2 * Lk(1, 1), c.c2 * Lk(1, -1), c.c2 * Lk(1, 0), c.c4 * Lk(0, 0) - c.c5 * Lk(2, 0)}};
        for (int row = 0; row < 4; ++row)
            for (int col = 0; col < 4; ++col)
                EXPECT_NEAR(m[col][row], expected[row][col], 1e-14)
                    << "channel " << ch << " row " << row << " col " << col;
    }
}

// n^T M n (eq. 13) = sum A_l L_lm Y_lm(n) (eq. 11) for every unit normal.
TEST(IrradianceMatrices, GiveTheSameIrradianceAsTheCoefficients) {
    for (double seed : {0.0, 0.9, 2.7}) {
        const probe::RadianceSH L = someRadiance(2, seed);
        const probe::IrradianceMatrices M = probe::irradianceMatrices(L);
        for (const dvec3& n : probe_test::randomDirections(300, 41)) {
            const dvec3 expected = referenceIrradiance(L, n);
            const dvec3 byMatrix = probe::evaluateIrradiance(M, n);
            const dvec3 bySH = probe::evaluateIrradiance(L, n);
            EXPECT_LT(glm::length(byMatrix - expected), 1e-12 * glm::length(expected));
            EXPECT_LT(glm::length(bySH - expected), 1e-12 * glm::length(expected));
        }
    }
}

// Order 1: the same matrix with every l = 2 term zero.
TEST(IrradianceMatrices, OrderOneHasNoSecondBand) {
    const probe::RadianceSH L1 = someRadiance(1, 0.4);
    const probe::IrradianceMatrices M = probe::irradianceMatrices(L1);
    const probe::MatrixConstants c = probe::matrixConstants();
    for (const glm::dmat4* m : {&M.r, &M.g, &M.b})
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col)
                EXPECT_EQ((*m)[col][row], 0.0) << "row " << row << " col " << col;
    EXPECT_NEAR(M.g[3][3], c.c4 * L1.L[0].y, 1e-15);
    EXPECT_NEAR(M.b[0][3], c.c2 * L1.L[3].z, 1e-15);
    EXPECT_NEAR(M.r[3][1], c.c2 * L1.L[1].x, 1e-15);
    EXPECT_NEAR(M.r[2][3], c.c2 * L1.L[2].x, 1e-15);
    // Equal to the order-2 matrices of the same coefficients with the l = 2 band zeroed.
    probe::RadianceSH L2(2);
    for (std::size_t k = 0; k < 4; ++k) L2.L[k] = L1.L[k];
    const probe::IrradianceMatrices M2 = probe::irradianceMatrices(L2);
    EXPECT_EQ(M.r, M2.r);
    EXPECT_EQ(M.g, M2.g);
    EXPECT_EQ(M.b, M2.b);
    for (const dvec3& n : probe_test::randomDirections(100, 42)) {
        const dvec3 expected = referenceIrradiance(L1, n);
        EXPECT_LT(glm::length(probe::evaluateIrradiance(M, n) - expected), 1e-12 * glm::length(expected));
    }
}

TEST(EvaluateIrradiance, AnyOrderFollowsEquationEleven) {
    const probe::RadianceSH L = someRadiance(4, 0.2);
    for (const dvec3& n : probe_test::randomDirections(100, 43)) {
        const dvec3 expected = referenceIrradiance(L, n);
        EXPECT_LT(glm::length(probe::evaluateIrradiance(L, n) - expected), 1e-12 * glm::length(expected));
    }
}

TEST(EvaluateRadiance, IsTheBandLimitedSum) {
    const probe::RadianceSH L = someRadiance(4, 0.6);
    for (const dvec3& d : probe_test::randomDirections(100, 44)) {
        const std::vector<double> y = probe_test::referenceBasis(4, d);
        dvec3 expected(0.0);
        for (std::size_t k = 0; k < y.size(); ++k) expected += L.L[k] * y[k];
        EXPECT_LT(glm::length(probe::evaluateRadiance(L, d) - expected), 1e-12 * glm::length(expected));
    }
}

// A constant environment L: L00 = 2 sqrt(pi) L gives E = pi L for every normal, both ways.
TEST(EvaluateIrradiance, WhiteFurnaceGivesPiTimesTheRadiance) {
    probe::RadianceSH L(2);
    const dvec3 radiance(1.0, 0.5, 2.0);
    L.L[0] = 2.0 * std::sqrt(kPi) * radiance;
    const probe::IrradianceMatrices M = probe::irradianceMatrices(L);
    for (const dvec3& n : probe_test::randomDirections(50, 45)) {
        EXPECT_LT(glm::length(probe::evaluateIrradiance(M, n) - kPi * radiance), 1e-12);
        EXPECT_LT(glm::length(probe::evaluateIrradiance(L, n) - kPi * radiance), 1e-12);
    }
}

}  // namespace
