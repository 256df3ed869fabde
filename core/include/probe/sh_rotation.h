// Exact rotation of SH coefficients of order <= 2, band by band (no re-projection).
//
// A rotated environment L_R(d) = L(R^-1 d) keeps each band l in itself (Y_lm of one l span a
// space that rotations map onto itself). In the paper's basis the bands are polynomials:
//   l = 1:  sum_m L_1m Y_1m(d) = k1 a . d,       a = (L11, L1-1, L10)  (k1 = K_11)
//   l = 2:  sum_m L_2m Y_2m(d) = d^T Q d,         Q symmetric, trace 0 (on the unit sphere
//           x^2 + y^2 + z^2 = 1 turns 3z^2 - 1 into 2z^2 - x^2 - y^2)
// so that L_R has a' = R a and Q' = R Q R^T: one 3x3 product per band, exact up to round-off.
// The irradiance then obeys E_R(n) = E(R^-1 n), since A_l is the same for every m of a band.
#pragma once

#include <glm/mat3x3.hpp>

#include "probe/coefficients.h"

namespace probe {

// R = three.js Matrix4.makeRotationY(theta): [[c, 0, s], [0, 1, 0], [-s, 0, c]] (rows), a
// right-handed rotation by theta about +Y. `degrees` is reduced to [-180, 180) first, and
// multiples of 90 degrees give exact 0 and +-1, so 360 is exactly the identity.
glm::dmat3 rotationAboutY(double degrees);

// The coefficients of d -> L(R^-1 d). R must be a rotation (orthonormal, det +1);
// L.order <= 2 (throws Error(Internal) above).
RadianceSH rotated(const RadianceSH& L, const glm::dmat3& R);

}  // namespace probe
