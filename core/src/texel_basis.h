// Private to the projection: the integral of the SH basis over one texel of a cube face or of
// a disc. A pixel is the mean radiance over its texel, so the coefficient an image defines is
// the sum over texels of value x (integral of Y_lm over the texel); the basis at the texel's
// centre times its solid angle is only a midpoint rule for it, which fails where the mapping
// bends inside a texel (small faces, the discs' rims). Equirect's integrals separate and have
// their closed forms in its tables (projection_tables.cpp).
#pragma once

#include "probe/layout.h"

namespace probe::detail {

// Both integrate to `digits` significant digits of the texel's largest integral (17: to
// rounding in double; 10: the float tables, whose own rounding is 6e-8).
//
// out[k] = integral of Y_k over texel (column, row) of a face of `size` texels
// spanning [-1, 1]^2 in s and t, in the face's frame (direction (s, t, 1)/|(s, t, 1)|),
// k < coefficientCount(order).
void cubeTexelBasis(int order, int digits, int size, int column, int row, double* out);

// out[k] = integral of Y_k over texel (x, y) of an N x N disc image (the disc of radius 1
// fills it, u right, v up; the part of a texel outside the disc sees nothing), paper frame.
// `kind`: Layout::Angular or Layout::MirrorBall (layout.h).
void discTexelBasis(Layout kind, int order, int digits, int N, int x, int y, double* out);

}  // namespace probe::detail
