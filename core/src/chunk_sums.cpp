// One image row into the sums of its chunk: the equirect row kernel, or the quadrant segments
// of a disc or of the cube faces the row crosses, or (the slow oracle) texel by texel.
#include "chunk_sums.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "probe/sh.h"
#include "quadrature.h"
#include "texel_basis.h"

namespace probe::detail {

RowProjector::RowProjector(Layout layout_, int width, int height, const ProjectOptions& options_)
    : layout(layout_), w(width), h(height), options(options_) {
    K = coefficientCount(options.order);
    kernels = rowKernels(options.order, options.lanes);
    if (perTexel()) {
        if (isCube()) {
            cells = cubeCells(layout, width, height);
            for (const CubeCell& cell : cells) cellTransforms.push_back(basisTransform(cell.P, options.order));
        }
        return;
    }
    if (layout == Layout::Equirect) {
        equirect = equirectTables(width, height, options.solidAngles);
    } else if (layout == Layout::Angular || layout == Layout::MirrorBall) {
        quadrant = quadrantTables(layout, width, options.solidAngles, options.order,
                                  options.precision);
        sets = 4;
    } else {
        cells = cubeCells(layout, width, height);
        quadrant = quadrantTables(Layout::Cross, cells[0].size, options.solidAngles, options.order,
                                  options.precision);
        sets = 4 * int(cells.size());
    }
}

std::vector<LocalBasisGroup> RowProjector::basisGroups() const {
    if (perTexel()) return {LocalBasisGroup{0, 1, std::nullopt}};
    if (layout == Layout::Equirect) {
        AxisMap P;  // paper d = (-l.x, l.z, l.y)
        P.from = {0, 2, 1};
        P.sign = {-1, 1, 1};
        return {LocalBasisGroup{0, 1, P}};
    }
    if (!isCube()) return {LocalBasisGroup{0, 4, std::nullopt}};
    std::vector<LocalBasisGroup> groups;
    for (std::size_t c = 0; c < cells.size(); ++c) groups.push_back({int(c) * 4, 4, cells[c].P});
    return groups;
}

// Min, max, and the peak: the first texel of largest float Rec. 709 luminance
// (0.2126 r + 0.7152 g) + 0.0722 b, the kernels' expression; only a segment whose largest
// value beats the chunk's best is searched again, for the texel.
void RowProjector::finishRange(int y, int x0, int n, const float* px, const RowRange& r,
                               ChunkSums& s) const {
    for (int c = 0; c < 3; ++c) {
        s.min[c] = std::min(s.min[c], double(r.lo[c]));
        s.max[c] = std::max(s.max[c], double(r.hi[c]));
    }
    if (!(r.lumMax > s.peakFloat)) return;
    for (int i = 0; i < n; ++i) {
        const float* p = px + 3 * i;
        const float v = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
        if (v > s.peakFloat) {
            s.peakFloat = v;
            s.peakLuminance = luminance(p);
            s.peakX = x0 + i;
            s.peakY = y;
        }
    }
}

void RowProjector::equirectRow(int y, const float* px, ChunkSums& s) const {
    const EquirectTables& t = *equirect;
    const int order = options.order, J = modeCount(order);
    double S[modeCount(kMaxOrder) * 3];
    RowRange range;
    if (options.precision == SumPrecision::Float) {
        kernels.eqFloat(px, w, t.modes.data(), t.modeStride, S, range);
        if (!allFinite(S, J * 3))
            kernels.eqDouble(px, w, t.modesDouble.data(), S, range);  // overflow
    } else {
        kernels.eqDouble(px, w, t.modesDouble.data(), S, range);
    }
    const double* rf = &t.rowFactor[std::size_t(y) * kPairs];
    double* L = s.L.data();
    for (int l = 0; l <= order; ++l) {
        const double f0 = rf[pairIndex(l, 0)];
        for (int c = 0; c < 3; ++c) L[shIndex(l, 0) * 3 + c] += f0 * S[c];
        for (int m = 1; m <= l; ++m) {
            const double f = rf[pairIndex(l, m)];
            for (int c = 0; c < 3; ++c) {
                L[shIndex(l, m) * 3 + c] += f * S[(2 * m - 1) * 3 + c];
                L[shIndex(l, -m) * 3 + c] += f * S[(2 * m) * 3 + c];
            }
        }
    }
    finishRange(y, 0, w, px, range, s);
}

// `count` texels of quadrant row b starting at image column x0; `left`: mirrored in x (the
// table is read backwards from column odd + count - 1).
void RowProjector::segment(int y, int x0, int count, int b, bool left, int set, const float* px,
                           ChunkSums& s) const {
    if (count <= 0) return;
    const QuadrantTables& q = *quadrant;
    const std::size_t row = std::size_t(b) * q.quadrant;
    const SegmentTable table{&q.basis[row], q.basisDouble.empty() ? nullptr : &q.basisDouble[row],
                             q.stride, left, q.odd + count - 1};
    const float* p = px + std::size_t(3) * x0;
    const int K3 = K * 3;
    double* L = &s.L[std::size_t(set) * K3];
    RowRange range;
    if (options.precision == SumPrecision::Float) {
        double part[kMaxCoefficients * 3] = {};
        kernels.soaF(p, table, count, part, range);
        if (!allFinite(part, K3)) {  // overflow of float lanes: again in double
            std::fill(part, part + K3, 0.0);
            kernels.soaD(p, table, count, part, range);
        }
        for (int i = 0; i < K3; ++i) L[i] += part[i];
    } else {
        kernels.soaD(p, table, count, L, range);
    }
    finishRange(y, x0, count, p, range, s);
}

// One quadrant row's texels a < end on both sides of the vertical axis of a disc or face
// whose first column is x0: left pixels [x0 + quadrant - end, x0 + half), right pixels
// [x0 + half, x0 + half + end). Float sums fold mirrored pairs (soaFloatPair); double sums,
// and float sums that overflow, take the two sides apart.
void RowProjector::halves(int y, int x0, int end, int b, int set, const float* px,
                          ChunkSums& s) const {
    const QuadrantTables& q = *quadrant;
    const int odd = q.odd;
    const int leftStart = x0 + q.quadrant - end, leftCount = end - odd, right = x0 + q.half;
    if (options.precision == SumPrecision::Double || end <= odd) {
        segment(y, leftStart, leftCount, b, true, set + 1, px, s);
        segment(y, right, end, b, false, set, px, s);
        return;
    }
    const std::size_t row = std::size_t(b) * q.quadrant;
    const SegmentTable table{&q.basis[row], nullptr, q.stride, false, 0};
    const int K3 = K * 3;
    double part[kMaxCoefficients * 3] = {};
    RowRange range;
    // Right texel a at column right + a; its mirror at x0 + quadrant - 1 - a.
    kernels.pairF(px + std::size_t(3) * right, px + std::size_t(3) * (x0 + q.quadrant - 1), table,
                  odd, end, part, range);
    if (!allFinite(part, K3)) {  // overflow of float lanes: each side again, in double
        segment(y, leftStart, leftCount, b, true, set + 1, px, s);
        segment(y, right, end, b, false, set, px, s);
        return;
    }
    double* L = &s.L[std::size_t(set) * K3];
    for (int i = 0; i < K3; ++i) L[i] += part[i];
    finishRange(y, leftStart, leftCount, px + std::size_t(3) * leftStart, range, s);
    if (odd) segment(y, right, 1, b, false, set, px, s);  // the centre column, x = 0
    finishRange(y, right + odd, end - odd, px + std::size_t(3) * (right + odd), range, s);
}

namespace {

// The Gauss-Legendre rules over one equirect texel, in theta and in phi: every texel of a
// W x H image spans the same intervals, so they are built once per image size.
struct EquirectTexelRules {
    int order = 0, w = 0, h = 0, nt = 0, np = 0;
    double xt[32], wt[32], xp[32], wp[32];
    EquirectTexelRules(int order_, int w_, int h_) : order(order_), w(w_), h(h_) {
        nt = gaussNodesForFrequency(order + 1, std::numbers::pi / h);
        np = gaussNodesForFrequency(order + 1, 2 * std::numbers::pi / w);
        gaussLegendre(nt, xt, wt);
        gaussLegendre(np, xp, wp);
    }
};

// The integral of Y_k over equirect texel (x, y) in the paper frame, by Gauss-Legendre in
// theta and phi (the oracle: independent of the tables' closed forms), into Yint[k].
void equirectTexelIntegral(const EquirectTexelRules& rules, int order, int w, int h, int x, int y,
                           double* Yint) {
    using std::numbers::pi;
    const double theta0 = pi * y / h, theta1 = pi * (y + 1) / h;
    const double phi0 = 2 * pi * x / w - pi, phi1 = 2 * pi * (x + 1) / w - pi;
    const int nt = rules.nt, np = rules.np;
    const double *xt = rules.xt, *wt = rules.wt, *xp = rules.xp, *wp = rules.wp;
    double Y[kMaxCoefficients];
    const int K = coefficientCount(order);
    std::fill(Yint, Yint + K, 0.0);
    for (int i = 0; i < nt; ++i) {
        const double t = 0.5 * (theta0 + theta1) + 0.5 * (theta1 - theta0) * xt[i];
        const double wi = 0.5 * (theta1 - theta0) * wt[i] * std::sin(t);
        for (int j = 0; j < np; ++j) {
            const double f = 0.5 * (phi0 + phi1) + 0.5 * (phi1 - phi0) * xp[j];
            const double weight = wi * 0.5 * (phi1 - phi0) * wp[j];
            // paper d = (-l.x, l.z, l.y), l = (sin t cos f, sin t sin f, cos t)
            shEvaluate(order, {-std::sin(t) * std::cos(f), std::cos(t), std::sin(t) * std::sin(f)}, Y);
            for (int k = 0; k < K; ++k) Yint[k] += weight * Y[k];
        }
    }
}

}  // namespace

// The integral of the basis over texel (x, y) in the paper frame (exact solid angles), into
// Yint[k]: equirect by its own quadrature, the discs and cube faces by texel_basis.h (the cube
// texel in its face's frame, then the face's map to the paper frame).
void RowProjector::texelIntegral(int x, int y, double* Yint) const {
    if (layout == Layout::Equirect) {
        thread_local std::optional<EquirectTexelRules> rules;
        if (!rules || rules->order != options.order || rules->w != w || rules->h != h)
            rules.emplace(options.order, w, h);
        return equirectTexelIntegral(*rules, options.order, w, h, x, y, Yint);
    }
    if (!isCube()) return discTexelBasis(layout, options.order, 17, w, x, y, Yint);
    for (std::size_t c = 0; c < cells.size(); ++c) {
        const CubeCell& cell = cells[c];
        if (x < cell.x0 || x >= cell.x0 + cell.size || y < cell.y0 || y >= cell.y0 + cell.size)
            continue;
        double local[kMaxCoefficients];
        cubeTexelBasis(options.order, 17, cell.size, x - cell.x0, y - cell.y0, local);
        const std::vector<double>& T = cellTransforms[c];
        for (int k = 0; k < K; ++k) {
            Yint[k] = 0.0;
            for (int j = 0; j < K; ++j) Yint[k] += T[std::size_t(k) * K + j] * local[j];
        }
        return;
    }
    std::fill(Yint, Yint + K, 0.0);
}

void RowProjector::perTexelRow(int y, const float* pixels, ChunkSums& s) const {
    double Y[kMaxCoefficients];
    const int n = K;
    // Exact solid angles: each texel's integral of the basis (the image as pixels); the
    // midpoint rule: the basis at the texel's centre.
    const bool integrate = options.solidAngles == SolidAngleRule::Exact;
    for (int x = 0; x < w; ++x) {
        const TexelGeometry g = texelGeometry(layout, w, h, x, y);
        double omega = g.solidAngle;
        if (options.solidAngles == SolidAngleRule::Midpoint && omega > 0.0) {
            // Midpoint rule: Jacobian at the centre times the texel's area.
            if (layout == Layout::Equirect) {
                const double st = std::sqrt(std::max(0.0, 1.0 - g.direction.y * g.direction.y));
                omega = (2 * std::numbers::pi / w) * (std::numbers::pi / h) * st;
            }
        }
        if (omega <= 0.0) continue;
        const float* p = pixels + 3 * x;
        if (integrate && p[0] == 0.0f && p[1] == 0.0f && p[2] == 0.0f) {
            std::fill(Y, Y + n, 0.0);  // adds nothing: its integral is not needed
        } else if (integrate) {
            texelIntegral(x, y, Y);
            for (int k = 0; k < n; ++k) Y[k] /= omega;
        } else {
            shEvaluate(options.order, g.direction, Y);
        }
        const double r = p[0] * omega, gg = p[1] * omega, b = p[2] * omega;
        for (int k = 0; k < n; ++k) {
            s.L[k * 3 + 0] += r * Y[k];
            s.L[k * 3 + 1] += gg * Y[k];
            s.L[k * 3 + 2] += b * Y[k];
        }
        s.weighted[0] += r;
        s.weighted[1] += gg;
        s.weighted[2] += b;
        s.solidAngle += omega;
        for (int c = 0; c < 3; ++c) {
            s.min[c] = std::min(s.min[c], double(p[c]));
            s.max[c] = std::max(s.max[c], double(p[c]));
        }
        const double lum = luminance(p);
        if (lum > s.peakLuminance) {
            s.peakLuminance = lum;
            s.peakX = x;
            s.peakY = y;
        }
        ++s.texels;
    }
}

void RowProjector::processRow(int y, const float* px, ChunkSums& s) const {
    if (perTexel()) return perTexelRow(y, px, s);
    if (layout == Layout::Equirect) return equirectRow(y, px, s);
    const QuadrantTables& q = *quadrant;
    const auto rowOf = [&](int j, int& b, bool& upper) {
        upper = j < q.half;
        b = upper ? q.side - 1 - j - q.half : j - q.half;
    };
    if (!isCube()) {
        int b;
        bool upper;
        rowOf(y, b, upper);
        const int set = upper ? 2 : 0;
        halves(y, 0, q.extent[b], b, set, px, s);
        return;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
        const CubeCell& cell = cells[c];
        if (y < cell.y0 || y >= cell.y0 + cell.size) continue;
        int b;
        bool upper;
        rowOf(y - cell.y0, b, upper);
        const int set = int(c) * 4 + (upper ? 2 : 0);
        halves(y, cell.x0, q.quadrant, b, set, px, s);
    }
}

}  // namespace probe::detail
