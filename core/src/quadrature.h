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

}  // namespace probe::detail
