#include "probe/irradiance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

namespace probe {

using std::numbers::pi;

// Eq. 9: A_0 = pi, A_1 = 2 pi/3, A_l = 0 for odd l > 1, and for even l
// A_l = 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2).
double cosineLobe(int l) {
    if (l == 0) return pi;
    if (l == 1) return 2.0 * pi / 3.0;
    if (l % 2 == 1) return 0.0;
    double binomial = 1.0;  // l! / ((l/2)!)^2 / 2^l
    for (int i = 1; i <= l / 2; ++i) binomial *= double(l / 2 + i) / double(i) / 4.0;
    const double sign = (l / 2 - 1) % 2 == 0 ? 1.0 : -1.0;
    return 2.0 * pi * sign / double((l + 2) * (l - 1)) * binomial;
}

IrradianceSH irradiance(const RadianceSH& L) {
    IrradianceSH E(L.order);
    for (int l = 0; l <= L.order; ++l)
        for (int m = -l; m <= l; ++m) E.E[shIndex(l, m)] = cosineLobe(l) * L.L[shIndex(l, m)];
    return E;
}

// With Y22 = k22 (x^2 - y^2), Y2-2 = 2 k22 xy, Y20 = k20 (3z^2 - 1), Y11 = k1 x, Y00 = k0:
// c1 = A2 k22, c2 = A1 k1 / 2, c3 = 3 A2 k20, c4 = A0 k0, c5 = A2 k20 (eq. 13; c2 is halved
// because n^T M n counts each off-diagonal entry twice, M[0][3] x and M[3][0] x).
MatrixConstants matrixConstants() {
    const double k0 = shNormalization(0, 0);
    const double k1 = shNormalization(1, 1);       // Q_1^1 = 1
    const double k20 = shNormalization(2, 0) / 2;  // P_2 = (3z^2 - 1)/2
    const double k22 = shNormalization(2, 2) * 3;  // Q_2^2 = 3
    const double A0 = cosineLobe(0), A1 = cosineLobe(1), A2 = cosineLobe(2);
    return {A2 * k22, A1 * k1 / 2.0, 3.0 * A2 * k20, A0 * k0, A2 * k20};
}

// Eq. 12 for one channel.
static glm::dmat4 channelMatrix(const RadianceSH& sh, int c) {
    const auto [c1, c2, c3, c4, c5] = matrixConstants();
    auto L = [&](int l, int m) { return l <= sh.order ? sh.L[shIndex(l, m)][c] : 0.0; };
    const double rows[4][4] = {
        {c1 * L(2, 2), c1 * L(2, -2), c1 * L(2, 1), c2 * L(1, 1)},
        {c1 * L(2, -2), -c1 * L(2, 2), c1 * L(2, -1), c2 * L(1, -1)},
        {c1 * L(2, 1), c1 * L(2, -1), c3 * L(2, 0), c2 * L(1, 0)},
        {c2 * L(1, 1), c2 * L(1, -1), c2 * L(1, 0), c4 * L(0, 0) - c5 * L(2, 0)},
    };
    glm::dmat4 M(0.0);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) M[j][i] = rows[i][j];  // glm: M[column][row]
    return M;
}

IrradianceMatrices irradianceMatrices(const RadianceSH& L) {
    return {channelMatrix(L, 0), channelMatrix(L, 1), channelMatrix(L, 2)};
}

static double quadraticForm(const glm::dmat4& M, glm::dvec3 n) {
    const glm::dvec4 v(n, 1.0);
    return glm::dot(v, M * v);
}

glm::dvec3 evaluateIrradiance(const IrradianceMatrices& M, glm::dvec3 n) {
    return {quadraticForm(M.r, n), quadraticForm(M.g, n), quadraticForm(M.b, n)};
}

namespace {

// A_l of every band up to kMaxOrder: cosineLobe's values, computed once.
const std::array<double, kMaxOrder + 1>& cosineLobes() {
    static const std::array<double, kMaxOrder + 1> a = [] {
        std::array<double, kMaxOrder + 1> t{};
        for (int l = 0; l <= kMaxOrder; ++l) t[std::size_t(l)] = cosineLobe(l);
        return t;
    }();
    return a;
}

}  // namespace

// Eq. 11: E(n) = sum_lm A_l L_lm Y_lm(n).
glm::dvec3 evaluateIrradiance(const RadianceSH& L, glm::dvec3 n) {
    const std::array<double, kMaxOrder + 1>& A = cosineLobes();
    double Y[kMaxCoefficients];
    shEvaluate(L.order, n, Y);
    glm::dvec3 sum(0.0);
    for (int l = 0; l <= L.order; ++l)
        for (int m = -l; m <= l; ++m)
            sum += A[std::size_t(l)] * L.L[shIndex(l, m)] * Y[shIndex(l, m)];
    return sum;
}

glm::dvec3 evaluateRadiance(const RadianceSH& L, glm::dvec3 d) {
    double Y[kMaxCoefficients];
    shEvaluate(L.order, d, Y);
    glm::dvec3 sum(0.0);
    for (int k = 0; k < coefficientCount(L.order); ++k) sum += L.L[k] * Y[k];
    return sum;
}

}  // namespace probe
