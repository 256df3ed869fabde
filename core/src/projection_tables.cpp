// Geometry tables of the projection, computed once per (layout, size, solid-angle rule) and
// kept in the table cache (table_cache.h); and the fixed per-band matrices from a local basis to
// the paper's.
#include "projection_tables.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>
#include <tuple>

#include "quadrature.h"
#include "row_blocks.h"
#include "table_cache.h"
#include "texel_basis.h"

namespace probe::detail {

using std::numbers::pi;

std::size_t EquirectTables::bytes() const {
    return rowFactor.size() * sizeof(double) + modes.size() * sizeof(float) +
           modesDouble.size() * sizeof(double);
}

std::size_t QuadrantTables::bytes() const {
    return w.size() * sizeof(float) + basis.size() * sizeof(float) +
           basisDouble.size() * sizeof(double) + extent.size() * sizeof(int);
}

double mirrorSignX(int m) {
    if (m == 0) return 1.0;
    const double s = (std::abs(m) % 2 == 0) ? 1.0 : -1.0;  // (-1)^|m|
    return m > 0 ? s : -s;
}

double mirrorSignY(int m) { return m < 0 ? -1.0 : 1.0; }

namespace {

// Q_l^m(z) for m <= l <= order (the recurrence of sh.cpp), into q[pairIndex(l, m)].
void legendreQ(int order, double z, double* q) {
    for (int m = 0; m <= order; ++m) {
        double qPrev = 0.0, qm = 1.0;
        for (int i = 1; i <= m; ++i) qm *= 2.0 * i - 1.0;
        for (int l = m; l <= order; ++l) {
            if (l == m + 1) {
                const double next = (2.0 * m + 1.0) * z * qm;
                qPrev = qm;
                qm = next;
            } else if (l > m + 1) {
                const double next = ((2.0 * l - 1.0) * z * qm - (l + m - 1.0) * qPrev) / (l - m);
                qPrev = qm;
                qm = next;
            }
            q[pairIndex(l, m)] = qm;
        }
    }
}

// f(row) for every row in [0, n), the hardware threads taking rows in turn (rows of unequal
// cost: an octant's row b has b + 1 texels); results do not depend on the thread count.
template <class F>
void parallelRows(int n, F f, int fewest = 64) {
    const int threads = std::clamp(hardwareThreads(), 1, 64);
    const auto rows = [&](int first, int step) {
        for (int r = first; r < n; r += step) f(r);
    };
    if (n < fewest || threads == 1) return rows(0, 1);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(rows, t, threads);
    rows(0, threads);
    for (auto& th : pool) th.join();
}

// The integral of Q_l^m(cos theta) sin^m theta over one row's band of the sphere,
// int_{theta0}^{theta1} Q_l^m(cos t) sin^m t sin t dt, into out[pairIndex(l, m)]: the polar
// half of the integral of Y_lm over a texel (the other half, in phi, has a closed form). The
// integrand is a trigonometric polynomial of degree at most kMaxOrder + 1 in t, which 16
// Gauss-Legendre nodes integrate to rounding on any interval of length <= pi.
void polarIntegrals(double theta0, double theta1, double* out) {
    constexpr int kNodes = 16;
    static const auto rule = [] {
        std::pair<std::array<double, kNodes>, std::array<double, kNodes>> r;
        gaussLegendre(kNodes, r.first.data(), r.second.data());
        return r;
    }();
    std::fill(out, out + kPairs, 0.0);
    const double half = 0.5 * (theta1 - theta0), mid = 0.5 * (theta1 + theta0);
    for (int i = 0; i < kNodes; ++i) {
        const double t = mid + half * rule.first[i];
        const double sinT = std::sin(t), weight = half * rule.second[i] * sinT;
        double q[kPairs];
        legendreQ(kMaxOrder, std::cos(t), q);
        for (int l = 0; l <= kMaxOrder; ++l) {
            double sinPow = 1.0;
            for (int m = 0; m <= l; ++m) {
                out[pairIndex(l, m)] += weight * q[pairIndex(l, m)] * sinPow;
                sinPow *= sinT;
            }
        }
    }
}

std::shared_ptr<const EquirectTables> buildEquirect(int w, int h, SolidAngleRule rule) {
    auto t = std::make_shared<EquirectTables>();
    t->width = w;
    t->height = h;
    t->rowFactor.assign(std::size_t(h) * kPairs, 0.0);
    double K[kPairs];
    for (int l = 0; l <= kMaxOrder; ++l)
        for (int m = 0; m <= l; ++m) K[pairIndex(l, m)] = shNormalization(l, m);
    double rowSum = 0.0;
    for (int y = 0; y < h; ++y) {
        const double theta0 = pi * y / h, theta1 = pi * (y + 1) / h;
        const double theta = 0.5 * (theta0 + theta1);
        const double sinTheta = std::sin(theta), cosTheta = std::cos(theta);
        // Exact: (2 pi/W)(cos theta0 - cos theta1), written as in layout.cpp.
        const double omega = rule == SolidAngleRule::Exact
                                 ? (2 * pi / w) * 2 * sinTheta * std::sin(0.5 * (theta1 - theta0))
                                 : (2 * pi / w) * (pi / h) * sinTheta;
        rowSum += omega;
        double* factor = &t->rowFactor[std::size_t(y) * kPairs];
        if (rule == SolidAngleRule::Exact) {
            // Exact for the image as pixels (each texel the mean radiance over it): the integral
            // of Y_lm over the texel, K_lm (the polar integral) (the azimuthal one). Over a
            // column [phi - pi/W, phi + pi/W], cos(m phi') and sin(m phi') integrate to
            // (2 pi/W) sinc(m pi/W) times their value at the centre, so the kernel's modes at the
            // centre stay and the sinc joins the row factor.
            double polar[kPairs];
            polarIntegrals(theta0, theta1, polar);
            for (int l = 0; l <= kMaxOrder; ++l)
                for (int m = 0; m <= l; ++m) {
                    const double u = m * pi / w;
                    const double sinc = m == 0 ? 1.0 : std::sin(u) / u;
                    factor[pairIndex(l, m)] =
                        (2 * pi / w) * K[pairIndex(l, m)] * polar[pairIndex(l, m)] * sinc;
                }
            continue;
        }
        double q[kPairs];
        legendreQ(kMaxOrder, cosTheta, q);
        for (int l = 0; l <= kMaxOrder; ++l) {
            double sinPow = 1.0;
            for (int m = 0; m <= l; ++m) {
                factor[pairIndex(l, m)] = omega * K[pairIndex(l, m)] * q[pairIndex(l, m)] * sinPow;
                sinPow *= sinTheta;
            }
        }
    }
    const std::size_t n = std::size_t(3) * w;
    t->modeStride = std::max(1, w / 2);
    t->modes.assign(std::size_t(2 * kMaxOrder) * t->modeStride, 0.0f);
    t->modesDouble.resize(2 * kMaxOrder * n);
    for (int x = 0; x < w; ++x) {
        const double phi = 2 * pi * (x + 0.5) / w - pi;
        for (int m = 1; m <= kMaxOrder; ++m) {
            const double c = std::cos(m * phi), s = std::sin(m * phi);
            for (int ch = 0; ch < 3; ++ch) {
                const std::size_t i = std::size_t(3) * x + ch;
                t->modesDouble[(2 * m - 2) * n + i] = c;
                t->modesDouble[(2 * m - 1) * n + i] = s;
            }
            if (x < w / 2) {
                t->modes[std::size_t(2 * m - 2) * t->modeStride + x] = float(c);
                t->modes[std::size_t(2 * m - 1) * t->modeStride + x] = float(s);
            }
        }
    }
    t->solidAngleSum = rowSum * w;
    t->texels = std::size_t(w) * std::size_t(h);
    return t;
}

double angularG(double r) { return 1.0 - std::cos(pi * r); }
double mirrorBallG(double r) { return 2.0 * r * r; }

// Solid angle and direction of one disc texel (u0..u1, v0..v1, centre u, v), as discTexel in
// layout.cpp (Green's theorem, texelSolidAngleDisc) for rim texels and small discs; interior
// texels of an angular map use 3 x 3 Gauss-Legendre (N <= 256) or the Taylor expansion of the
// integral of the Jacobian over the square, h^2 (f + h^2/24 Laplacian f) (N > 256), both
// accurate to ~1e-10 relative; a mirror ball's interior texels have exactly 4 h^2.
void discTexelFast(bool angular, int N, double u0, double v0, double u1, double v1,
                   SolidAngleRule rule, glm::dvec3& dir, double& omega) {
    const double u = 0.5 * (u0 + u1), v = 0.5 * (v0 + v1);
    const double r = std::sqrt(u * u + v * v);
    const double h = u1 - u0;
    const double farU = std::max(std::abs(u0), std::abs(u1)),
                 farV = std::max(std::abs(v0), std::abs(v1));
    const bool interior = farU * farU + farV * farV < 1.0;
    double sinT = 0.0, cosT = 1.0;
    if (angular) {
        sinT = std::sin(pi * r);
        cosT = std::cos(pi * r);
    }
    if (rule == SolidAngleRule::Midpoint) {
        const double f = angular ? (r > 0 ? pi * sinT / r : pi * pi) : 4.0;
        omega = r <= 1.0 ? h * h * f : 0.0;
    } else if (!interior || N <= 32) {
        omega = texelSolidAngleDisc(u0, v0, u1, v1, angular ? angularG : mirrorBallG);
    } else if (!angular) {
        omega = 4.0 * h * h;
    } else if (N <= 256) {
        // 3 x 3 Gauss-Legendre over the square (error ~ (pi h/2)^6 / 15750 relative).
        static const double node[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
        static const double weight[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
        double sum = 0.0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                const double uu = u + 0.5 * h * node[i], vv = v + 0.5 * h * node[j];
                const double rr = std::sqrt(uu * uu + vv * vv);
                sum += weight[i] * weight[j] * (rr > 0 ? pi * std::sin(pi * rr) / rr : pi * pi);
            }
        omega = 0.25 * h * h * sum;
    } else {
        // f = pi^2 g(rho), g = sin(rho)/rho, rho = pi r; Laplacian f = pi^4 (g'' + g'/rho).
        const double rho = pi * r;
        double g, lap;
        if (rho < 0.05) {
            const double r2 = rho * rho;
            g = 1.0 - r2 / 6.0 + r2 * r2 / 120.0;
            lap = -2.0 / 3.0 + 2.0 * r2 / 15.0 - r2 * r2 / 140.0;
        } else {
            g = sinT / rho;
            lap = -sinT / rho - cosT / (rho * rho) + sinT / (rho * rho * rho);
        }
        omega = h * h * (pi * pi * g + h * h / 24.0 * pi * pi * pi * pi * lap);
    }
    if (r > 1.0) {
        dir = {0, 0, -1};  // a rim texel whose centre lies outside the disc (layout.cpp)
    } else if (angular) {
        const double s = r > 0 ? sinT / r : 0.0;
        dir = glm::normalize(glm::dvec3(s * u, s * v, cosT));
    } else {
        const double nz = std::sqrt(std::max(0.0, 1.0 - r * r));
        dir = glm::normalize(glm::dvec3(2 * nz * u, 2 * nz * v, 2 * nz * nz - 1));
    }
}

// The basis of one texel (a, b) of the quadrant into out (K values): its integral (exact) or
// the basis at its centre times its solid angle (midpoint), in the quadrant's frame.
void quadrantTexelBasis(Layout kind, int N, int a, int b, SolidAngleRule rule, int order,
                        int digits, const glm::dvec3& centre, double omega, double* out) {
    if (rule == SolidAngleRule::Midpoint || omega <= 0.0) {
        shEvaluate(order, centre, out);
        for (int k = 0; k < coefficientCount(order); ++k) out[k] *= omega;
        return;
    }
    const int half = N / 2;
    if (kind == Layout::Cross) return cubeTexelBasis(order, digits, N, half + a, half + b, out);
    discTexelBasis(kind, order, digits, N, half + a, half + b, out);
}

std::shared_ptr<const QuadrantTables> buildQuadrant(Layout kind, int side, SolidAngleRule rule,
                                                    int order, SumPrecision precision) {
    auto t = std::make_shared<QuadrantTables>();
    const int N = side, half = N / 2, Q = N - half;
    t->side = N;
    t->half = half;
    t->odd = N % 2;
    t->quadrant = Q;
    const std::size_t n = std::size_t(Q) * Q;
    const int K = order < 0 ? 0 : coefficientCount(order);
    t->K = K;
    t->stride = n;
    t->w.assign(n, 0.0f);
    std::vector<double> omegaD(n, 0.0);
    // The integrals go straight into the table of the precision asked for.
    const bool inDouble = precision == SumPrecision::Double;
    (inDouble ? t->basisDouble.resize(std::size_t(K) * n) : t->basis.resize(std::size_t(K) * n));
    float* toFloat = inDouble ? nullptr : t->basis.data();
    double* toDouble = inDouble ? t->basisDouble.data() : nullptr;
    const auto store = [&](std::size_t at, double v) {
        if (toDouble)
            toDouble[at] = v;
        else
            toFloat[at] = float(v);
    };
    const bool cube = kind == Layout::Cross;
    const bool angular = kind == Layout::Angular;
    // The transpose (b, a) of a texel mirrors it: disc (x, y) -> (-y, -x), face (s, t) -> (t, s),
    // same solid angle, its basis integrals those of the texel under that map.
    AxisMap transpose;
    transpose.from = {1, 0, 2};
    if (!cube) transpose.sign = {-1, -1, 1};
    const std::vector<double> T = K > 0 ? basisTransform(transpose, order) : std::vector<double>{};
    // Float tables round to 6e-8: 10 digits of integration are plenty for them.
    const int digits = precision == SumPrecision::Double ? 17 : 10;
    // One octant (a <= b), the other by the transpose below. Row b has b + 1 texels: the
    // threads take rows in turn.
    parallelRows(Q, [&](int b) {
        double B[kMaxCoefficients];
        {
            for (int a = 0; a <= b; ++a) {
                glm::dvec3 dir;
                double omega;
                if (cube) {
                    const double d = 2.0 / N;
                    const double s0 = -1.0 + (half + a) * d, t0 = -1.0 + (half + b) * d;
                    const double s = s0 + 0.5 * d, tt = t0 + 0.5 * d;
                    const double len2 = s * s + tt * tt + 1.0;
                    dir = glm::normalize(glm::dvec3(s, tt, 1.0));
                    omega = rule == SolidAngleRule::Exact ? cubeSolidAngle(s0, t0, s0 + d, t0 + d)
                                                          : d * d / (len2 * std::sqrt(len2));
                } else {
                    const double hN = 0.5 * N;
                    const int x = half + a, y = half + b;
                    const double u0 = (x - hN) / hN, u1 = (x + 1 - hN) / hN;
                    const double v0 = (hN - y - 1) / hN, v1 = (hN - y) / hN;
                    discTexelFast(angular, N, u0, v0, u1, v1, rule, dir, omega);
                }
                omega = std::max(0.0, omega);
                const std::size_t i = std::size_t(b) * Q + a, j = std::size_t(a) * Q + b;
                omegaD[i] = omegaD[j] = omega;
                if (K == 0) continue;
                quadrantTexelBasis(kind, N, a, b, rule, order, digits, dir, omega, B);
                for (int k = 0; k < K; ++k) store(std::size_t(k) * n + i, B[k]);
            }
        }
    });
    // The other octant, texel (a, b) with a > b from texel (b, a): the transpose's matrix is a
    // signed permutation of each band (its nonzero entries only), in 32 x 32 tiles so that
    // the column reads stay in cache.
    std::vector<std::pair<int, std::pair<int, double>>> nonzero;
    for (int k = 0; k < K; ++k)
        for (int k2 = 0; k2 < K; ++k2)
            if (T[std::size_t(k) * K + k2] != 0.0)
                nonzero.push_back({k, {k2, T[std::size_t(k) * K + k2]}});
    constexpr int kTile = 32;
    const auto read = [&](std::size_t at) { return toDouble ? toDouble[at] : double(toFloat[at]); };
    parallelRows((Q + kTile - 1) / kTile,
                 [&](int tile) {
                     const int b0 = tile * kTile, b1 = std::min(Q, b0 + kTile);
                     for (int a0 = b0; a0 < Q; a0 += kTile) {
                         const int a1 = std::min(Q, a0 + kTile);
                         for (int b = b0; b < b1; ++b)
                             for (int a = std::max(a0, b + 1); a < a1; ++a) {
                                 const std::size_t to = std::size_t(b) * Q + a,
                                                   from = std::size_t(a) * Q + b;
                                 double v[kMaxCoefficients] = {};
                                 for (const auto& [k, term] : nonzero)
                                     v[k] += term.second * read(std::size_t(term.first) * n + from);
                                 for (int k = 0; k < K; ++k) store(std::size_t(k) * n + to, v[k]);
                             }
                     }
                 },
                 2);
    t->extent.assign(Q, 0);
    double sum = 0.0;
    std::size_t texels = 0;
    for (int b = 0; b < Q; ++b) {
        int end = 0;
        for (int a = 0; a < Q; ++a)
            if (omegaD[std::size_t(b) * Q + a] > 0.0) end = a + 1;
        t->extent[b] = end;
        const double rowMult = (t->odd && b == 0) ? 1.0 : 2.0;
        for (int a = 0; a < end; ++a) {
            const std::size_t i = std::size_t(b) * Q + a;
            const double omega = omegaD[i];
            t->w[i] = float(omega);
            const double mult = rowMult * ((t->odd && a == 0) ? 1.0 : 2.0);
            sum += mult * omega;
            if (omega > 0.0) texels += std::size_t(mult);
        }
    }
    if (inDouble) t->basis.assign(t->basisDouble.begin(), t->basisDouble.end());
    t->solidAngleSum = sum;
    t->texels = texels;
    return t;
}

}  // namespace

std::shared_ptr<const EquirectTables> equirectTables(int width, int height, SolidAngleRule rule) {
    return cachedTable<EquirectTables>({kEquirectTables, width, height, int(rule), 0, 0},
                                       [&] { return buildEquirect(width, height, rule); });
}

std::shared_ptr<const QuadrantTables> quadrantTables(Layout kind, int side, SolidAngleRule rule,
                                                     int order, SumPrecision precision) {
    return cachedTable<QuadrantTables>(
        {kQuadrantTables + int(kind), side, side, int(rule), order, int(precision)},
        [&] { return buildQuadrant(kind, side, rule, order, precision); });
}

// ---------------------------------------------------------------- basis transforms

namespace {

std::vector<double> computeBasisTransform(const AxisMap& P, int order) {
    const int K = coefficientCount(order);
    // Gauss-Legendre in z (8 nodes: exact to degree 15) times 16 uniform phi nodes: exact for
    // the products of two harmonics of degree <= 4 each.
    constexpr int nz = 8, nPhi = 16;
    double zs[nz], ws[nz];
    detail::gaussLegendre(nz, zs, ws);
    std::vector<double> T(std::size_t(K) * K, 0.0);
    double Yp[kMaxCoefficients], Yl[kMaxCoefficients];
    for (int i = 0; i < nz; ++i) {
        const double st = std::sqrt(std::max(0.0, 1.0 - zs[i] * zs[i]));
        for (int j = 0; j < nPhi; ++j) {
            const double phi = 2 * pi * (j + 0.5) / nPhi;
            const glm::dvec3 l(st * std::cos(phi), st * std::sin(phi), zs[i]);
            shEvaluate(order, P.apply(l), Yp);
            shEvaluate(order, l, Yl);
            const double w = ws[i] * 2 * pi / nPhi;
            for (int a = 0; a < K; ++a)
                for (int b = 0; b < K; ++b) T[std::size_t(a) * K + b] += w * Yp[a] * Yl[b];
        }
    }
    // Block-diagonal by band; entries that are zero come out at ~1e-17.
    for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b) {
            double& v = T[std::size_t(a) * K + b];
            if (int(std::sqrt(double(a))) != int(std::sqrt(double(b))) || std::abs(v) < 1e-13)
                v = 0.0;
        }
    return T;
}

}  // namespace

// Every projection of a cube layout or an equirect asks for the same few transforms (an axis
// map per face, per order): each is computed once per process (48 axis maps x 5 orders at most).
std::vector<double> basisTransform(const AxisMap& P, int order) {
    using Key = std::tuple<std::array<int, 3>, std::array<double, 3>, int>;
    static std::mutex mutex;
    static std::map<Key, std::vector<double>> cache;
    const Key key{P.from, P.sign, order};
    {
        std::lock_guard lock(mutex);
        if (auto it = cache.find(key); it != cache.end()) return it->second;
    }
    std::vector<double> T = computeBasisTransform(P, order);
    std::lock_guard lock(mutex);
    return cache.emplace(key, std::move(T)).first->second;
}

// Each group: the mirror sign of every set (bit 0 of its index: mirrored in x, bit 1: in y)
// brings its sums to the group's local basis, then T of the group's map takes them to the
// paper basis (a group without a map is in the paper basis already).
std::vector<double> toPaperBasis(const std::vector<double>& local, int order,
                                 const std::vector<LocalBasisGroup>& groups) {
    const int K = coefficientCount(order);
    std::vector<double> paper(std::size_t(K) * 3, 0.0);
    for (const LocalBasisGroup& g : groups) {
        std::vector<double> sum(std::size_t(K) * 3, 0.0);
        for (int q = 0; q < g.setCount; ++q) {
            const double* L = &local[std::size_t(g.firstSet + q) * K * 3];
            for (int l = 0; l * l < K; ++l)
                for (int m = -l; m <= l; ++m) {
                    const int k = shIndex(l, m);
                    const double sign =
                        ((q & 1) ? mirrorSignX(m) : 1.0) * ((q & 2) ? mirrorSignY(m) : 1.0);
                    for (int c = 0; c < 3; ++c) sum[k * 3 + c] += sign * L[k * 3 + c];
                }
        }
        if (!g.P) {
            for (std::size_t i = 0; i < sum.size(); ++i) paper[i] += sum[i];
            continue;
        }
        const std::vector<double> T = basisTransform(*g.P, order);
        for (int k = 0; k < K; ++k)
            for (int c = 0; c < 3; ++c) {
                double v = 0.0;
                for (int j = 0; j < K; ++j) v += T[std::size_t(k) * K + j] * sum[j * 3 + c];
                paper[k * 3 + c] += v;
            }
    }
    return paper;
}

// ---------------------------------------------------------------- cube cells

std::vector<CubeCell> cubeCells(Layout layout, int w, int h) {
    struct Placed {
        CubeFace face;
        int cx, cy;
        bool rotated;
    };
    std::vector<Placed> placed;
    int F;
    if (layout == Layout::Strip || layout == Layout::Faces) {
        const bool horizontal = w >= h;
        F = horizontal ? h : w;
        for (int f = 0; f < 6; ++f)
            placed.push_back({kCubeFaces[f], horizontal ? f : 0, horizontal ? 0 : f, false});
    } else {
        const bool horizontal = w > h;
        F = horizontal ? w / 4 : w / 3;
        placed = {{CubeFace::PY, 1, 0, false},
                  {CubeFace::NX, 0, 1, false},
                  {CubeFace::PZ, 1, 1, false},
                  {CubeFace::PX, 2, 1, false},
                  {CubeFace::NY, 1, 2, false}};
        placed.push_back(horizontal ? Placed{CubeFace::NZ, 3, 1, false}
                                    : Placed{CubeFace::NZ, 1, 3, true});
    }
    std::vector<CubeCell> cells;
    for (const Placed& p : placed) {
        const glm::dvec3 c0 = cubeFaceDirection(p.face, 0, 0);
        const glm::dvec3 cs = cubeFaceDirection(p.face, 1, 0) - c0;
        const glm::dvec3 ct = cubeFaceDirection(p.face, 0, 1) - c0;
        const double rot = p.rotated ? -1.0 : 1.0;
        CubeCell cell;
        cell.x0 = p.cx * F;
        cell.y0 = p.cy * F;
        cell.size = F;
        for (int i = 0; i < 3; ++i) {
            if (cs[i] != 0)
                cell.P.from[i] = 0, cell.P.sign[i] = rot * cs[i];
            else if (ct[i] != 0)
                cell.P.from[i] = 1, cell.P.sign[i] = rot * ct[i];
            else
                cell.P.from[i] = 2, cell.P.sign[i] = c0[i];
        }
        cells.push_back(cell);
    }
    std::sort(cells.begin(), cells.end(), [](const CubeCell& a, const CubeCell& b) {
        return a.y0 != b.y0 ? a.y0 < b.y0 : a.x0 < b.x0;
    });
    return cells;
}

}  // namespace probe::detail
