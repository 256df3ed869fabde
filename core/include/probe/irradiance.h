// Derived forms of the paper: cosine-lobe factors A_l (eq. 8-9), irradiance coefficients,
// the constants c1..c5 and the matrices of eq. 12, and E(n) (eq. 11 and eq. 13).
#pragma once

#include <glm/vec3.hpp>

#include "probe/coefficients.h"

namespace probe {

// A_l: pi, 2 pi/3, pi/4, 0, -pi/24, ... (eq. 9; zero for odd l > 1).
double cosineLobe(int l);

IrradianceSH irradiance(const RadianceSH& L);

struct MatrixConstants {
    double c1, c2, c3, c4, c5;
};
// Derived from A_l and the basis normalisation: c1 = 0.429043 ... c5 = 0.247708.
MatrixConstants matrixConstants();

// Eq. 12 per channel; order 1 keeps only the l <= 1 terms. Requires L.order >= 1.
IrradianceMatrices irradianceMatrices(const RadianceSH& L);

// E(n) = n^T M n (eq. 13): the exact code the shader runs, in double. n unit.
glm::dvec3 evaluateIrradiance(const IrradianceMatrices& M, glm::dvec3 n);
// E(n) = sum A_l L_lm Y_lm(n) (eq. 11), any order.
glm::dvec3 evaluateIrradiance(const RadianceSH& L, glm::dvec3 n);
// L(d) = sum L_lm Y_lm(d): the band-limited radiance.
glm::dvec3 evaluateRadiance(const RadianceSH& L, glm::dvec3 d);

}  // namespace probe
