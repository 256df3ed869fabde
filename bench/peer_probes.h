// The synthetic probes of the peers benchmark, with their exact coefficients (paper frame):
//  - band-limited: sum_k c_k Y_k of order 2, every coefficient non-zero, of mixed signs and
//    distinct sizes (so a wrong sign or a swapped axis in a peer's frame mapping shows), with
//    L00 large enough that the radiance is positive everywhere (RGBE holds no negatives);
//    texels hold the texel average (probe_test::renderEnvironment, 2 x 2 sub-samples weighted
//    by the Jacobian), as tests/core do;
//  - sky + sun: a uniform sky of 1 and a 0.5-degree disc of 5e4 times that; its coefficients
//    by Funk-Hecke (integral over the cap of Y_lm = Y_lm(s) 2 pi integral_{cos a}^1 P_l), as
//    tests/speed do; texels hold the exact fraction of their solid angle inside the disc (a
//    one-dimensional integral per texel, not sub-sample counting, whose 1/n error would
//    dominate every tool's).
#pragma once

#include <glm/vec3.hpp>
#include <vector>

#include "probe/image.h"
#include "probe/layout.h"

namespace probe_bench {

std::vector<glm::dvec3> bandLimitedCoefficients();
// Equirect (width = 2 height) or Strip (width = 6 height: faces +X -X +Y -Y +Z -Z).
probe::Image bandLimitedImage(probe::Layout layout, int width, int height);

struct Sun {
    glm::dvec3 direction;  // unit, paper frame
    double halfAngle;      // radians
    double radiance;       // times the sky's 1
};
Sun standardSun();
std::vector<glm::dvec3> sunCoefficients(const Sun& sun);
// Equirect only.
probe::Image sunImage(int width, int height, const Sun& sun);

}  // namespace probe_bench
