// Internal to core: the quadrature rules several files use.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

namespace probe::detail {

// n equal-area Fibonacci points on the unit sphere: z uniform in (-1, 1), the azimuth
// advancing by the golden angle.
std::vector<glm::dvec3> fibonacciSphere(int n);

// Gauss-Legendre nodes x[i] and weights w[i] on [-1, 1] (n of each), by Newton's iteration
// on P_n: exact for polynomials of degree 2n - 1.
void gaussLegendre(int n, double* x, double* w);

// The n-point Gauss-Legendre rule on [-1, 1], built once per n (1 <= n <= kMaxGaussNodes).
constexpr int kMaxGaussNodes = 64;
struct GaussRule {
    int n = 0;
    double x[kMaxGaussNodes], w[kMaxGaussNodes];
};
const GaussRule& gaussRule(int n);

// Gauss-Legendre nodes enough to integrate e^(i k t), k <= frequency, over an interval of
// length `length` to `tolerance` (default: rounding): the rule's error is about
// (k length / 2)^(2n) / (2n)!. At least `least`, at most 32.
int gaussNodesForFrequency(int frequency, double length, double tolerance = 1e-18, int least = 3);

}  // namespace probe::detail
