// Distinct types for the quantities derived from a probe, each knowing its order and using
// the paper's index convention k = l*l + l + m.
#pragma once

#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "probe/frame.h"
#include "probe/sh.h"

namespace probe {

// Radiance coefficients L_lm (RGB), the projection of the environment (eq. 1-2 of the paper).
struct RadianceSH {
    int order = 2;
    std::vector<glm::dvec3> L;  // coefficientCount(order) entries
    explicit RadianceSH(int o = 2) : order(o), L(coefficientCount(o), glm::dvec3(0.0)) {}
};

// Irradiance coefficients E_lm = A_l L_lm (eq. 7-9).
struct IrradianceSH {
    int order = 2;
    std::vector<glm::dvec3> E;
    explicit IrradianceSH(int o = 2) : order(o), E(coefficientCount(o), glm::dvec3(0.0)) {}
};

// The shader-ready matrices of eq. 12, E(n) = n^T M n with n = (x, y, z, 1); glm is
// column-major like GL, so glm::value_ptr gives the 16 numbers for uniformMatrix4fv.
struct IrradianceMatrices {
    glm::dmat4 r{0.0}, g{0.0}, b{0.0};
};

// The same coefficients in another frame (computed in the paper frame; threejs negates the
// coefficients odd in x: L11, L2-2, L21 at order 2, and their like at higher orders).
RadianceSH toFrame(const RadianceSH& paper, Frame frame);

}  // namespace probe
