// The real SH basis without the Condon-Shortley phase, built from its closed form:
//   Y_l0 = K_l0 P_l(z),  Y_lm = sqrt(2) K_lm P_l^m(z) cos(m phi),  Y_l-m = sqrt(2) K_lm P_l^m(z)
//   sin(m phi),
// with P_l^m(z) = sin^m(theta) Q_l^m(z) and sin^m(theta) e^{i m phi} = (x + i y)^m, so that
// no trigonometry is needed: Y_lm = sqrt(2) K_lm Q_l^m(z) Re((x + i y)^m), and Im for m < 0.
#include "probe/sh.h"

#include <array>
#include <cmath>
#include <numbers>

namespace probe {

namespace {

double factorial(int n) {
    double f = 1.0;
    for (int i = 2; i <= n; ++i) f *= i;
    return f;
}

}  // namespace

double shNormalization(int l, int m) {
    const int am = std::abs(m);
    const double k = std::sqrt((2.0 * l + 1.0) / (4.0 * std::numbers::pi) * factorial(l - am) /
                               factorial(l + am));
    return m == 0 ? k : std::sqrt(2.0) * k;
}

namespace {

// K_lm of every band up to kMaxOrder, by shIndex(l, m) for m >= 0: shNormalization's values,
// computed once (its factorials and square roots cost more than the rest of an evaluation).
const std::array<double, kMaxCoefficients>& normalizations() {
    static const std::array<double, kMaxCoefficients> k = [] {
        std::array<double, kMaxCoefficients> t{};
        for (int l = 0; l <= kMaxOrder; ++l)
            for (int m = 0; m <= l; ++m) t[std::size_t(shIndex(l, m))] = shNormalization(l, m);
        return t;
    }();
    return k;
}

// The basis up to band `order`, known when compiled, so that the loops unroll (the same
// operations in the same order as for any other order: the bands below are the same bits).
template <int order>
void evaluateBasis(const std::array<double, kMaxCoefficients>& K, glm::dvec3 d, double* out) {
    const double x = d.x, y = d.y, z = d.z;
    // Re and Im of (x + i y)^m, m = 0..order.
    double C[kMaxOrder + 1], S[kMaxOrder + 1];
    C[0] = 1.0;
    S[0] = 0.0;
    for (int m = 1; m <= order; ++m) {
        C[m] = x * C[m - 1] - y * S[m - 1];
        S[m] = x * S[m - 1] + y * C[m - 1];
    }
    for (int m = 0; m <= order; ++m) {
        // Q_m^m = (2m-1)!!, Q_{m+1}^m = (2m+1) z Q_m^m,
        // Q_l^m = ((2l-1) z Q_{l-1}^m - (l+m-1) Q_{l-2}^m) / (l-m).
        double qPrev = 0.0;
        double q = 1.0;
        for (int i = 1; i <= m; ++i) q *= 2.0 * i - 1.0;
        for (int l = m; l <= order; ++l) {
            if (l == m + 1) {
                const double next = (2.0 * m + 1.0) * z * q;
                qPrev = q;
                q = next;
            } else if (l > m + 1) {
                const double next = ((2.0 * l - 1.0) * z * q - (l + m - 1.0) * qPrev) / (l - m);
                qPrev = q;
                q = next;
            }
            const double kq = K[std::size_t(shIndex(l, m))] * q;
            if (m == 0) {
                out[shIndex(l, 0)] = kq;
            } else {
                out[shIndex(l, m)] = kq * C[m];
                out[shIndex(l, -m)] = kq * S[m];
            }
        }
    }
}

}  // namespace

void shEvaluate(int order, glm::dvec3 d, double* out) {
    const std::array<double, kMaxCoefficients>& K = normalizations();
    switch (order) {
        case 0:
            return evaluateBasis<0>(K, d, out);
        case 1:
            return evaluateBasis<1>(K, d, out);
        case 2:
            return evaluateBasis<2>(K, d, out);
        case 3:
            return evaluateBasis<3>(K, d, out);
        case 4:
            return evaluateBasis<4>(K, d, out);
        default:
            return;  // no band (order < 0); orders above kMaxOrder have no basis here
    }
}

}  // namespace probe
