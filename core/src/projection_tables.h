// Private to the projection: cached per-layout geometry tables and the local-basis transforms.
// See projection.h for the scheme; the geometry conventions are those of layout.h.
#pragma once

#include <array>
#include <cstddef>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <vector>

#include "probe/layout.h"
#include "probe/projection.h"
#include "probe/sh.h"

namespace probe::detail {

// Index of the pair (l, m >= 0) for l <= kMaxOrder: l (l + 1)/2 + m.
constexpr int pairIndex(int l, int m) { return l * (l + 1) / 2 + m; }
constexpr int kPairs = pairIndex(kMaxOrder, kMaxOrder) + 1;
// Fourier modes of one row: 1, cos phi, sin phi, cos 2 phi, ... sin(order phi).
constexpr int modeCount(int order) { return 2 * order + 1; }

// Equirect, local frame l = (sin theta cos phi, sin theta sin phi, cos theta) (theta from the
// image's top, phi as in layout.h); paper d = (-l.x, l.z, l.y).
struct EquirectTables {
    int width = 0, height = 0;
    // rowFactor[y * kPairs + pairIndex(l, m)]: exact solid angles (the default): K_lm times the
    // integral of Q_l^m(cos theta) sin^m theta over the row times (2 pi/W) sinc(m pi/W), the
    // integral of the basis over a texel divided by its mode at the texel centre; midpoint:
    // dOmega_y K_lm Q_l^m(cos theta_y) sin^m theta_y.
    std::vector<double> rowFactor;
    // modes[(j - 1) * modeStride + x] = mode j (>= 1) at column x < W/2 (float kernel);
    // modesDouble[(j - 1) * 3W + 3x + c] = the same at every column, repeated for c = 0, 1, 2.
    std::vector<float> modes;
    int modeStride = 0;
    std::vector<double> modesDouble;
    double solidAngleSum = 0.0;
    std::size_t texels = 0;
    std::size_t bytes() const;
};

// One quadrant (u >= 0 and the image's lower half) of a disc or of a cube face, with
// pixel-centre coordinates a (column from the centre) and b (row from the centre):
// disc: image texel (half + a, half + b), in the paper frame;
// cube face: face texel (half + a, half + b), in the face's frame (direction (s, t, 1)/|.|).
// The other quadrants are its mirror images (x -> -x, y -> -y).
struct QuadrantTables {
    int side = 0;                   // N (disc) or F (face)
    int half = 0;                   // side / 2
    int odd = 0;                    // side % 2
    int quadrant = 0;               // side - half
    std::vector<int> extent;        // per row b: texels a < extent[b] have a solid angle > 0
    std::vector<float> w;           // [b * quadrant + a]: the texel's solid angle
    // The integral of Y_k over the texel (exact solid angles, the default: texel_basis.h) or
    // Y_k at its centre times its midpoint solid angle, k < K: basis[k * stride + b * quadrant
    // + a] in float, basisDouble the same in double (built for SumPrecision::Double only).
    int K = 0;
    std::size_t stride = 0;
    std::vector<float> basis;
    std::vector<double> basisDouble;
    double solidAngleSum = 0.0;     // over the whole disc or one whole face
    std::size_t texels = 0;
    std::size_t bytes() const;
};

std::shared_ptr<const EquirectTables> equirectTables(int width, int height, SolidAngleRule rule);
// kind: Layout::Angular, Layout::MirrorBall, or Layout::Cross for a cube face. The basis of
// `order` (-1: solid angles only) in `precision` (Double adds basisDouble).
std::shared_ptr<const QuadrantTables> quadrantTables(Layout kind, int side, SolidAngleRule rule,
                                                     int order, SumPrecision precision);

// A signed axis permutation: paper d[i] = sign[i] * l[from[i]].
struct AxisMap {
    std::array<int, 3> from{0, 1, 2};
    std::array<double, 3> sign{1, 1, 1};
    glm::dvec3 apply(glm::dvec3 l) const {
        return {sign[0] * l[from[0]], sign[1] * l[from[1]], sign[2] * l[from[2]]};
    }
};
// T[k * K + k'] = integral of Y_k(P l) Y_k'(l) over the sphere, K = coefficientCount(order):
// Y_k(P l) = sum_k' T[k][k'] Y_k'(l). Exact (Gauss-Legendre in z, uniform in phi).
std::vector<double> basisTransform(const AxisMap& P, int order);

// Consecutive sets of local sums (each K x 3) that share one local basis: sets firstSet ..
// firstSet + setCount - 1, mirror images of each other (bit 0 of the index within the group:
// mirrored in x, bit 1: in y); P maps the local basis to the paper's (none: the paper basis).
struct LocalBasisGroup {
    int firstSet = 0;
    int setCount = 1;
    std::optional<AxisMap> P;
};
// The local sums (sets x K x 3) in the paper basis (K x 3): per group, the mirror signs, then
// Y_k(P l) = sum_k' T[k][k'] Y_k'(l).
std::vector<double> toPaperBasis(const std::vector<double>& local, int order,
                                 const std::vector<LocalBasisGroup>& groups);

// The cube cells of a Cross, Strip or Faces image: origin, face size, and the map from the
// cell's local direction (s, t, 1) (s, t over the cell's own pixels) to the paper frame.
struct CubeCell {
    int x0 = 0, y0 = 0, size = 0;
    AxisMap P;
};
std::vector<CubeCell> cubeCells(Layout layout, int width, int height);

// Sign of Y_k under x -> -x and under y -> -y (paper basis, used for local bases too).
double mirrorSignX(int m);
double mirrorSignY(int m);

}  // namespace probe::detail
