// The real spherical-harmonic basis of Ramamoorthi and Hanrahan (2001), without the
// Condon-Shortley phase, index k = l*l + l + m:
//   Y00 = 0.282095; Y1-1 = 0.488603 y; Y10 = 0.488603 z; Y11 = 0.488603 x;
//   Y2-2 = 1.092548 xy; Y2-1 = 1.092548 yz; Y20 = 0.315392 (3z^2 - 1);
//   Y21 = 1.092548 xz; Y22 = 0.546274 (x^2 - y^2).
// Orders above 2 (up to kMaxOrder) follow the same construction (used by the error report).
#pragma once

#include <glm/vec3.hpp>

namespace probe {

constexpr int kMaxOrder = 4;
constexpr int coefficientCount(int order) { return (order + 1) * (order + 1); }
constexpr int shIndex(int l, int m) { return l * l + l + m; }
constexpr int kMaxCoefficients = coefficientCount(kMaxOrder);

// Normalisation K_lm = sqrt((2l+1)/(4 pi) (l-|m|)!/(l+|m|)!), times sqrt(2) for m != 0.
double shNormalization(int l, int m);

// Writes coefficientCount(order) values Y_k(d) for a unit direction d; order <= kMaxOrder.
void shEvaluate(int order, glm::dvec3 d, double* out);

}  // namespace probe
