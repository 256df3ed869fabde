// Probe layouts: for every texel, its direction in the `paper` frame and its EXACT solid
// angle; and the inverse, direction to (continuous) pixel position. Conventions (all in the
// paper frame; x right, y up in the image sense unless stated):
//
//  equirect   2:1. Pixel (x, y): phi = 2 pi (x + 0.5)/W - pi, theta = pi (y + 0.5)/H from +Y;
//             three.js direction (cos phi sin theta, cos theta, sin phi sin theta), then x negated
//             for paper. Exact texel solid angle (2 pi/W)(cos theta0 - cos theta1).
//  angular    1:1, Debevec light probe: centre +Z, up +Y, theta = pi r (probes/README.md), with
//             pixel centres. Texel solid angle = integral of pi sin(pi r)/r over the texel
//             clipped to the unit disc, exact by Green's theorem (texelSolidAngleDisc).
//  mirrorball 1:1, a chrome ball photographed orthographically by a camera on +Z looking toward
//             -Z, image up = +Y, image right = +X. The ball's normal at disc point (u, v) is
//             (u, v, sqrt(1 - r^2)); the texel sees the camera ray reflected about it, so the
//             centre sees +Z (the camera direction) and the rim sees -Z. The map is equal-area:
//             dOmega = 4 du dv, so a texel's solid angle is 4 x its area inside the disc.
//  cross      horizontal 4:3 (face F = W/4):      vertical 3:4 (F = W/3):
//                   .  +Y  .   .                        .  +Y  .
//                  -X  +Z  +X  -Z                      -X  +Z  +X
//                   .  -Y  .   .                        .  -Y  .
//                                                       .  -Z  .
//             each face as in the OpenGL cube-map table (below), except -Z in the vertical
//             cross, which is rotated by 180 degrees so that it joins -Y's bottom edge: its cell
//             pixel (s', t') sees (s', t', -1).
//  strip      6:1 left to right, or 1:6 top to bottom: +X -X +Y -Y +Z -Z.
//  faces      six square images px nx py ny pz nz (assembled into a 6:1 strip internally).
//
// Cube faces: s, t in [-1, 1] left to right and top to bottom over a face:
//  +X (1,-t,-s), -X (-1,-t,s), +Y (s,1,t), -Y (s,-1,-t), +Z (s,-t,1), -Z (-s,-t,-1).
// Texel solid angle: A(s0,t0) - A(s0,t1) - A(s1,t0) + A(s1,t1), A(s,t) = atan2(st, sqrt(s^2+t^2+1)).
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace probe {

enum class Layout { Equirect, Angular, MirrorBall, Cross, Strip, Faces };

std::string_view layoutName(Layout layout);  // "equirect", "angular", "mirrorball", ...
// The six-face layouts (cross, strip, faces) and the discs (angular, mirror ball).
bool isCubeLayout(Layout layout);
bool isDiscLayout(Layout layout);
std::optional<Layout> parseLayout(std::string_view name);  // nullopt for unknown names

struct LayoutChoice {
    Layout layout;
    bool guessed;  // true when chosen from the aspect ratio (`auto`)
};

// `requested` empty means auto: 2:1 equirect, 1:1 angular, 4:3 / 3:4 cross, 6:1 / 1:6 strip.
// Throws Error(Unusable, "wrong_shape") when the size does not fit the (chosen) layout.
LayoutChoice chooseLayout(std::optional<Layout> requested, int width, int height);

enum class CubeFace { PX = 0, NX, PY, NY, PZ, NZ };
constexpr std::array<CubeFace, 6> kCubeFaces = {CubeFace::PX, CubeFace::NX, CubeFace::PY,
                                                CubeFace::NY, CubeFace::PZ, CubeFace::NZ};

// Unnormalised direction of face coordinates s, t in [-1, 1] (the table above).
glm::dvec3 cubeFaceDirection(CubeFace face, double s, double t);
// Solid angle of the face region [s0, s1] x [t0, t1].
double cubeSolidAngle(double s0, double t0, double s1, double t1);

// Solid angle of the square [u0,u1]x[v0,v1] of the unit disc under a radial map with
// dOmega = f(r) du dv, given G(r) = integral_0^r f(s) s ds (Green's theorem on the square
// clipped to the disc).
double texelSolidAngleDisc(double u0, double v0, double u1, double v1, double (*G)(double r));

struct TexelGeometry {
    glm::dvec3 direction{0.0};  // unit, paper frame
    double solidAngle = 0.0;    // steradians; 0 for texels that map to no direction
};

// Geometry of texel (x, y) of a width x height image in `layout` (a checked shape).
TexelGeometry texelGeometry(Layout layout, int width, int height, int x, int y);
// The direction of texel (x, y)'s centre alone: texelGeometry's without the disc's exact solid
// angle (its slow part); a disc texel whose centre lies outside the disc sees -Z.
glm::dvec3 texelDirection(Layout layout, int width, int height, int x, int y);
// The face size of a cube layout (cross, strip, faces); 0 for the others.
int cubeFaceSize(Layout layout, int width, int height);

// Continuous pixel position (x, y in pixel units, texel centres at +0.5) that sees
// `direction` (paper frame, any length > 0).
glm::dvec2 directionToPixel(Layout layout, int width, int height, glm::dvec3 direction);

}  // namespace probe
