#include "quadrature.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace probe::detail {

std::vector<glm::dvec3> fibonacciSphere(int n) {
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    std::vector<glm::dvec3> points;
    points.reserve(std::size_t(n));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
        points.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
    }
    return points;
}

void gaussLegendre(int n, double* x, double* w) {
    for (int i = 0; i < n; ++i) {
        double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = z;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            const double dz = p1 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-16) break;
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

const GaussRule& gaussRule(int n) {
    static const auto rules = [] {
        std::array<GaussRule, kMaxGaussNodes + 1> r{};
        for (int i = 1; i <= kMaxGaussNodes; ++i) {
            r[i].n = i;
            gaussLegendre(i, r[i].x, r[i].w);
        }
        return r;
    }();
    return rules[std::clamp(n, 1, kMaxGaussNodes)];
}

int gaussNodesForFrequency(int frequency, double length, double tolerance, int least) {
    const double a = 0.5 * frequency * length;
    double bound = 1.0;
    for (int n = 1; n <= 32; ++n) {
        bound *= a * a / ((2.0 * n - 1.0) * (2.0 * n));
        if (n >= least && bound < tolerance) return n;
    }
    return 32;
}

}  // namespace probe::detail
