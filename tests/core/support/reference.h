// Independent oracles for the core tests: the SH basis from its textbook construction, the
// layouts' geometry written again from layout.h's comment and probes/README.md (never by
// calling the library), quadrature on the sphere and over disc texels, and the rendering of
// analytic environments into every layout. Nothing here calls probe_core except for the types
// Image and Layout, so a test comparing the library against these functions compares two
// independent derivations.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "probe/image.h"
#include "probe/layout.h"

namespace probe_test {

using glm::dvec3;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFourPi = 4.0 * kPi;

// ---- Spherical harmonics (the paper's real basis, no Condon-Shortley phase) ----

// P_l^m(x) for m >= 0 WITHOUT the (-1)^m phase, by the standard recurrences.
double associatedLegendre(int l, int m, double x);
// K_lm = sqrt((2l+1)/(4 pi) (l-|m|)!/(l+|m|)!), times sqrt(2) for m != 0.
double referenceNormalization(int l, int m);
// Y_lm(d) = K_lm P_l^|m|(z) cos(m phi) (m > 0), sin(|m| phi) (m < 0), phi = atan2(y, x).
double referenceY(int l, int m, dvec3 d);
// All coefficientCount(order) values in the order k = l*l + l + m.
std::vector<double> referenceBasis(int order, dvec3 d);
// The nine polynomials as printed in the paper, with the printed 6-digit constants.
double printedY(int k, dvec3 d);
// The same nine polynomials with their exact constants (sqrt(1/(4 pi)), sqrt(3/(4 pi)),
// sqrt(15/(4 pi)), sqrt(5/(16 pi)), sqrt(15/(16 pi))): fast, for rendering large images.
std::array<double, 9> exactOrder2Basis(dvec3 d);

// n unit directions, uniformly distributed, from a fixed seed.
std::vector<dvec3> randomDirections(int n, std::uint64_t seed);
// Angle in radians between two non-zero vectors (accurate for small angles).
double angleBetween(dvec3 a, dvec3 b);

// ---- Quadrature ----

struct QuadratureNode {
    double x;
    double w;
};
// n-point Gauss-Legendre rule on [a, b] (exact for polynomials of degree < 2n).
std::vector<QuadratureNode> gaussLegendre(int n, double a, double b);

struct SphereNode {
    dvec3 d;
    double w;
};
// Gauss-Legendre in z times the uniform rule in phi: exact for every product of spherical
// harmonics with l1 + l2 < min(2 nz, nPhi).
std::vector<SphereNode> sphereQuadrature(int nz, int nPhi);

// ---- Layout geometry, written again from layout.h (paper frame) ----

// What a continuous image position (px, py in pixel units, texel centres at +0.5) sees:
// the unit direction and the Jacobian dOmega / (dpx dpy).
struct PixelSample {
    dvec3 direction;
    double jacobian;
};

// The direction of cube face `face` (0..5 = +X -X +Y -Y +Z -Z) at s, t in [-1, 1]
// (probes/README.md), unnormalised.
dvec3 referenceCubeDirection(int face, double s, double t);

// Where a cube face sits in a layout's image: its cell origin in pixels, the face size F,
// and whether the cell is rotated by 180 degrees (the -Z cell of the vertical cross).
struct FaceCell {
    int face;
    int x0, y0;
    int size;
    bool rotated;
};
// The six cells of a cube layout (Cross, Strip, Faces) of the given image size.
std::vector<FaceCell> faceCells(probe::Layout layout, int width, int height);

std::optional<PixelSample> referenceSample(probe::Layout layout, int width, int height,
                                           double px, double py);
// Direction at the texel centre (nullopt where the centre maps to nothing, e.g. outside the
// disc or in an empty cross cell).
std::optional<dvec3> referenceTexelDirection(probe::Layout layout, int width, int height, int x,
                                             int y);
// The exact solid angle of a texel: closed forms for equirect and cube texels; for the disc
// layouts, Gauss-Legendre over the texel clipped to the unit disc, split where the circle
// crosses the texel's edges (accurate to ~1e-13 sr).
double referenceTexelSolidAngle(probe::Layout layout, int width, int height, int x, int y);
// What a texel of mean radiance 1 adds to each coefficient k < (order+1)^2 (the projection's
// contract): the integral of Y_k over the texel (exact for the image as pixels), by
// Gauss-Legendre in the image's x and y through referenceSample; the discs clipped to the
// circle column by column (reference.cpp). Empty where the texel sees nothing.
std::vector<double> referenceTexelBasis(probe::Layout layout, int width, int height, int x, int y,
                                        int order);
// Cube texel solid angle by 2-D Gauss-Legendre integration of dOmega = ds dt/(1+s^2+t^2)^1.5.
double cubeSolidAngleByQuadrature(double s0, double t0, double s1, double t1);
// Solid angle of [u0,u1]x[v0,v1] clipped to the unit disc under dOmega = f(r) du dv.
double discSolidAngleByQuadrature(double u0, double v0, double u1, double v1,
                                  double (*f)(double r));
double angularJacobian(double r);     // pi sin(pi r)/r
double mirrorBallJacobian(double r);  // 4

// ---- Environments ----

using Environment = std::function<dvec3(dvec3)>;

// The image a perfect camera records: each texel holds the solid-angle average of `L` over
// the texel, by an n x n midpoint rule weighted by the Jacobian (texels that see nothing stay 0;
// a rim texel whose sub-samples all miss the disc takes the value at the rim direction -Z).
probe::Image renderEnvironment(probe::Layout layout, int width, int height, const Environment& L,
                               int subsamples);

// The projection of `L` by a high-order sphere quadrature (the oracle for smooth L).
std::vector<dvec3> projectByQuadrature(const Environment& L, int order, int nz, int nPhi);

// Sum over channels of the band-limited environment sum_k c_k Y_k(d) (reference basis).
Environment bandLimited(const std::vector<dvec3>& coefficients);

// ---- Files ----

// The shared probes folder (PROBE_SHARED_DIR/probes), or empty when absent.
std::string sharedProbesDir();
std::vector<std::uint8_t> readFileBytes(const std::string& path);

}  // namespace probe_test
