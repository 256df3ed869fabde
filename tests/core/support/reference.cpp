#include "reference.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>

#include <glm/geometric.hpp>

namespace probe_test {

// ---- Spherical harmonics ----

double associatedLegendre(int l, int m, double x) {
    // P_m^m = (2m-1)!! (1-x^2)^(m/2); P_{m+1}^m = x (2m+1) P_m^m;
    // (l-m) P_l^m = (2l-1) x P_{l-1}^m - (l+m-1) P_{l-2}^m.
    const double sinTheta = std::sqrt(std::max(0.0, 1.0 - x * x));
    double pmm = 1.0;
    for (int i = 1; i <= m; ++i) pmm *= double(2 * i - 1) * sinTheta;
    if (l == m) return pmm;
    double pm1m = x * double(2 * m + 1) * pmm;
    if (l == m + 1) return pm1m;
    double pll = 0.0;
    for (int ll = m + 2; ll <= l; ++ll) {
        pll = (double(2 * ll - 1) * x * pm1m - double(ll + m - 1) * pmm) / double(ll - m);
        pmm = pm1m;
        pm1m = pll;
    }
    return pll;
}

static double factorial(int n) {
    double f = 1.0;
    for (int i = 2; i <= n; ++i) f *= double(i);
    return f;
}

double referenceNormalization(int l, int m) {
    const int am = std::abs(m);
    const double k = std::sqrt(double(2 * l + 1) / kFourPi * factorial(l - am) / factorial(l + am));
    return m == 0 ? k : std::sqrt(2.0) * k;
}

double referenceY(int l, int m, dvec3 d) {
    const double phi = std::atan2(d.y, d.x);
    const double p = associatedLegendre(l, std::abs(m), d.z);
    const double k = referenceNormalization(l, m);
    if (m > 0) return k * p * std::cos(double(m) * phi);
    if (m < 0) return k * p * std::sin(double(-m) * phi);
    return k * p;
}

std::vector<double> referenceBasis(int order, dvec3 d) {
    std::vector<double> y;
    for (int l = 0; l <= order; ++l)
        for (int m = -l; m <= l; ++m) y.push_back(referenceY(l, m, d));
    return y;
}

double printedY(int k, dvec3 d) {
    const double x = d.x, y = d.y, z = d.z;
    switch (k) {
        case 0: return 0.282095;
        case 1: return 0.488603 * y;
        case 2: return 0.488603 * z;
        case 3: return 0.488603 * x;
        case 4: return 1.092548 * x * y;
        case 5: return 1.092548 * y * z;
        case 6: return 0.315392 * (3.0 * z * z - 1.0);
        case 7: return 1.092548 * x * z;
        case 8: return 0.546274 * (x * x - y * y);
        default: throw std::out_of_range("printedY: k > 8");
    }
}

std::array<double, 9> exactOrder2Basis(dvec3 d) {
    const double k0 = std::sqrt(1.0 / kFourPi), k1 = std::sqrt(3.0 / kFourPi);
    const double k2 = std::sqrt(15.0 / kFourPi), k20 = std::sqrt(5.0 / (4.0 * kFourPi));
    const double k22 = std::sqrt(15.0 / (4.0 * kFourPi));
    const double x = d.x, y = d.y, z = d.z;
    return {k0,          k1 * y,     k1 * z, k1 * x, k2 * x * y, k2 * y * z,
            k20 * (3.0 * z * z - 1.0), k2 * x * z, k22 * (x * x - y * y)};
}

std::vector<dvec3> randomDirections(int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::vector<dvec3> directions;
    while (int(directions.size()) < n) {
        const dvec3 v(gauss(rng), gauss(rng), gauss(rng));
        if (glm::length(v) > 1e-6) directions.push_back(glm::normalize(v));
    }
    return directions;
}

double angleBetween(dvec3 a, dvec3 b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// ---- Quadrature ----

// The n-point rule on [-1, 1].
static std::vector<QuadratureNode> standardGaussLegendre(int n) {
    std::vector<QuadratureNode> nodes(std::size_t(n), QuadratureNode{0.0, 0.0});
    for (int i = 0; i < n; ++i) {
        // Newton's method on P_n from the Chebyshev guess.
        double x = std::cos(kPi * (double(i) + 0.75) / (double(n) + 0.5));
        double dp = 1.0;
        for (int iter = 0; iter < 100; ++iter) {
            double p0 = 1.0, p1 = x;
            for (int k = 2; k <= n; ++k) {
                const double p2 = (double(2 * k - 1) * x * p1 - double(k - 1) * p0) / double(k);
                p0 = p1;
                p1 = p2;
            }
            dp = double(n) * (x * p1 - p0) / (x * x - 1.0);
            const double dx = p1 / dp;
            x -= dx;
            if (std::abs(dx) < 1e-16) break;
        }
        nodes[std::size_t(i)] = {x, 2.0 / ((1.0 - x * x) * dp * dp)};
    }
    return nodes;
}

std::vector<QuadratureNode> gaussLegendre(int n, double a, double b) {
    static std::mutex mutex;
    static std::map<int, std::vector<QuadratureNode>> cache;
    std::vector<QuadratureNode> nodes;
    {
        const std::lock_guard<std::mutex> lock(mutex);
        auto it = cache.find(n);
        if (it == cache.end()) it = cache.emplace(n, standardGaussLegendre(n)).first;
        nodes = it->second;
    }
    for (QuadratureNode& node : nodes) node = {0.5 * (a + b) + 0.5 * (b - a) * node.x, 0.5 * (b - a) * node.w};
    return nodes;
}

std::vector<SphereNode> sphereQuadrature(int nz, int nPhi) {
    std::vector<SphereNode> nodes;
    for (const QuadratureNode& z : gaussLegendre(nz, -1.0, 1.0)) {
        const double sinTheta = std::sqrt(1.0 - z.x * z.x);
        for (int j = 0; j < nPhi; ++j) {
            const double phi = 2.0 * kPi * (double(j) + 0.5) / double(nPhi);
            nodes.push_back({dvec3(sinTheta * std::cos(phi), sinTheta * std::sin(phi), z.x),
                             z.w * 2.0 * kPi / double(nPhi)});
        }
    }
    return nodes;
}

// ---- Layout geometry ----

dvec3 referenceCubeDirection(int face, double s, double t) {
    switch (face) {
        case 0: return {1.0, -t, -s};
        case 1: return {-1.0, -t, s};
        case 2: return {s, 1.0, t};
        case 3: return {s, -1.0, -t};
        case 4: return {s, -t, 1.0};
        case 5: return {-s, -t, -1.0};
        default: throw std::out_of_range("referenceCubeDirection: face");
    }
}

std::vector<FaceCell> faceCells(probe::Layout layout, int width, int height) {
    using probe::Layout;
    std::vector<FaceCell> cells;
    if (layout == Layout::Cross && width * 3 == height * 4) {
        const int f = width / 4;
        // . +Y . . / -X +Z +X -Z / . -Y . .
        const int col[6] = {2, 0, 1, 1, 1, 3}, row[6] = {1, 1, 0, 2, 1, 1};
        for (int i = 0; i < 6; ++i) cells.push_back({i, col[i] * f, row[i] * f, f, false});
    } else if (layout == Layout::Cross && width * 4 == height * 3) {
        const int f = width / 3;
        // . +Y . / -X +Z +X / . -Y . / . -Z .  (-Z rotated by 180 degrees)
        const int col[6] = {2, 0, 1, 1, 1, 1}, row[6] = {1, 1, 0, 2, 1, 3};
        for (int i = 0; i < 6; ++i) cells.push_back({i, col[i] * f, row[i] * f, f, i == 5});
    } else if ((layout == Layout::Strip || layout == Layout::Faces) && width == 6 * height) {
        for (int i = 0; i < 6; ++i) cells.push_back({i, i * height, 0, height, false});
    } else if (layout == Layout::Strip && height == 6 * width) {
        for (int i = 0; i < 6; ++i) cells.push_back({i, 0, i * width, width, false});
    } else {
        throw std::invalid_argument("faceCells: not a cube layout of this shape");
    }
    return cells;
}

static std::optional<PixelSample> cubeSample(probe::Layout layout, int width, int height,
                                             double px, double py) {
    for (const FaceCell& c : faceCells(layout, width, height)) {
        if (px < c.x0 || px > c.x0 + c.size || py < c.y0 || py > c.y0 + c.size) continue;
        const double f = double(c.size);
        const double s = 2.0 * (px - c.x0) / f - 1.0, t = 2.0 * (py - c.y0) / f - 1.0;
        const dvec3 d = c.rotated ? dvec3(s, t, -1.0) : referenceCubeDirection(c.face, s, t);
        const double rho2 = 1.0 + s * s + t * t;
        return PixelSample{glm::normalize(d), (2.0 / f) * (2.0 / f) / (rho2 * std::sqrt(rho2))};
    }
    return std::nullopt;
}

static PixelSample equirectSample(int width, int height, double px, double py) {
    const double phi = 2.0 * kPi * px / double(width) - kPi;
    const double theta = kPi * py / double(height);
    // three.js direction (cos phi sin theta, cos theta, sin phi sin theta), x negated for paper.
    const dvec3 d(-std::cos(phi) * std::sin(theta), std::cos(theta), std::sin(phi) * std::sin(theta));
    return {d, std::sin(theta) * (2.0 * kPi / double(width)) * (kPi / double(height))};
}

double angularJacobian(double r) { return r < 1e-12 ? kPi * kPi : kPi * std::sin(kPi * r) / r; }
double mirrorBallJacobian(double) { return 4.0; }

static std::optional<PixelSample> discSample(probe::Layout layout, int n, double px, double py) {
    const double half = 0.5 * double(n);
    const double u = (px - half) / half, v = (half - py) / half;
    const double r = std::sqrt(u * u + v * v);
    if (r > 1.0) return std::nullopt;
    const double pixelArea = (2.0 / double(n)) * (2.0 / double(n));
    if (layout == probe::Layout::Angular) {
        // theta = pi r, phi = atan2(v, u) (probes/README.md).
        const double theta = kPi * r;
        const dvec3 d = r < 1e-300 ? dvec3(0.0, 0.0, 1.0)
                                   : dvec3(std::sin(theta) * u / r, std::sin(theta) * v / r,
                                           std::cos(theta));
        return PixelSample{d, angularJacobian(r) * pixelArea};
    }
    // Mirror ball: normal (u, v, nz); the camera ray (0, 0, -1) reflected about it.
    const double nz = std::sqrt(std::max(0.0, 1.0 - r * r));
    const dvec3 d(2.0 * u * nz, 2.0 * v * nz, 2.0 * nz * nz - 1.0);
    return PixelSample{glm::normalize(d), 4.0 * pixelArea};
}

std::optional<PixelSample> referenceSample(probe::Layout layout, int width, int height,
                                           double px, double py) {
    switch (layout) {
        case probe::Layout::Equirect: return equirectSample(width, height, px, py);
        case probe::Layout::Angular:
        case probe::Layout::MirrorBall: return discSample(layout, width, px, py);
        default: return cubeSample(layout, width, height, px, py);
    }
}

// Texel integrals of the basis for the discs and the cube faces, in image pixel coordinates
// through referenceSample. A cube texel: 24 x 24 Gauss-Legendre nodes (on 4 x 4 squares of
// it for faces under 8 texels, where the texel spans a large part of the face; 8 x 8 from 64
// texels a face, where the integrand's singularities are over 100 half-widths away). A disc texel
// more than 4 texels inside the rim: 12 x 12 nodes. One nearer, cut into 2 x 2 squares: columns in px split where the circle crosses the
// square's rows and at the disc's left and right ends, each column's rows clipped to the
// circle; both with the substitution x = a + (b - a)(3 w^2 - 2 w^3), which turns the square
// roots at the ends (the circle's, and the mirror ball's sqrt(1 - r^2) on the rim) into
// analytic functions of w; 28 nodes each.
static double smoothstepAt(double a, double b, double w, double& dx) {
    dx = (b - a) * 6.0 * w * (1.0 - w);
    return a + (b - a) * w * w * (3.0 - 2.0 * w);
}

static void addSampleBasis(probe::Layout layout, int width, int height, double px, double py,
                           double weight, int order, std::vector<double>& out) {
    const auto s = referenceSample(layout, width, height, px, py);
    if (!s) return;
    const std::vector<double> basis = referenceBasis(order, s->direction);
    for (std::size_t k = 0; k < out.size(); ++k) out[k] += weight * s->jacobian * basis[k];
}

static void discSquareBasis(probe::Layout layout, int n, double x0, double y0, double x1, double y1,
                            int order, std::vector<double>& out) {
    const double half = 0.5 * double(n);
    // The circle in pixels: (px - half)^2 + (py - half)^2 = half^2.
    std::vector<double> breaks = {x0, x1, 0.0, double(n)};
    for (double py : {y0, y1}) {
        const double dy = py - half;
        if (std::abs(dy) < half) {
            const double dx = std::sqrt(half * half - dy * dy);
            breaks.push_back(half + dx);
            breaks.push_back(half - dx);
        }
    }
    std::sort(breaks.begin(), breaks.end());
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
        const double a = std::max(breaks[i], x0), b = std::min(breaks[i + 1], x1);
        if (b <= a || b <= 0.0 || a >= double(n)) continue;
        for (const QuadratureNode& wx : gaussLegendre(28, 0.0, 1.0)) {
            double dpx;
            const double px = smoothstepAt(a, b, wx.x, dpx);
            const double dx = px - half;
            const double c = std::sqrt(std::max(0.0, half * half - dx * dx));
            const double lo = std::max(y0, half - c), hi = std::min(y1, half + c);
            if (hi <= lo) continue;
            for (const QuadratureNode& wy : gaussLegendre(28, 0.0, 1.0)) {
                double dpy;
                const double py = smoothstepAt(lo, hi, wy.x, dpy);
                addSampleBasis(layout, n, n, px, py, wx.w * wy.w * dpx * dpy, order, out);
            }
        }
    }
}

std::vector<double> referenceTexelBasis(probe::Layout layout, int width, int height, int x, int y,
                                        int order) {
    const std::size_t count = std::size_t((order + 1) * (order + 1));
    std::vector<double> out(count, 0.0);
    if (layout == probe::Layout::Angular || layout == probe::Layout::MirrorBall) {
        if (referenceTexelSolidAngle(layout, width, height, x, y) == 0.0) return {};
        // A texel more than 4 texels inside the rim: 12 x 12 nodes, 6 x 6 from 64 texels across
        // (the mirror ball's square root is singular only on the rim, 8 half-widths away or
        // more: rho^-12 < 1e-15; the angular map's integrand is entire and turns by under 0.3
        // radians over a texel there).
        const double half = 0.5 * double(width);
        const double fu = std::max(std::abs(x - half), std::abs(x + 1 - half)) / half;
        const double fv = std::max(std::abs(y - half), std::abs(y + 1 - half)) / half;
        if (std::sqrt(fu * fu + fv * fv) < 1.0 - 8.0 / width) {
            const int nodes = width < 64 ? 12 : 6;
            for (const QuadratureNode& a : gaussLegendre(nodes, y, y + 1))
                for (const QuadratureNode& b : gaussLegendre(nodes, x, x + 1))
                    addSampleBasis(layout, width, height, b.x, a.x, a.w * b.w, order, out);
            return out;
        }
        constexpr int S = 2;
        for (int i = 0; i < S; ++i)
            for (int j = 0; j < S; ++j)
                discSquareBasis(layout, width, x + double(i) / S, y + double(j) / S,
                                x + double(i + 1) / S, y + double(j + 1) / S, order, out);
        return out;
    }
    if (layout != probe::Layout::Equirect) {
        if (referenceTexelSolidAngle(layout, width, height, x, y) == 0.0) return {};
        const int F = faceCells(layout, width, height)[0].size;
        const int S = F < 8 ? 4 : 1, nodes = F < 64 ? 24 : 8;
        for (int i = 0; i < S; ++i)
            for (int j = 0; j < S; ++j)
                for (const QuadratureNode& a : gaussLegendre(nodes, y + double(j) / S, y + double(j + 1) / S))
                    for (const QuadratureNode& b : gaussLegendre(nodes, x + double(i) / S, x + double(i + 1) / S))
                        addSampleBasis(layout, width, height, b.x, a.x, a.w * b.w, order, out);
        return out;
    }
    // Over one texel the integrand is a trigonometric polynomial of low degree in theta and
    // phi spanning pi/height and 2 pi/width: 6 nodes a side integrate it to rounding from 64
    // columns up, 4 from 512 (bench/peers' oracle on 1k-4k probes).
    const int n = width <= 8 || height <= 4 ? 24 : (width < 64 ? 10 : (width < 512 ? 6 : 4));
    for (const QuadratureNode& a : gaussLegendre(n, y, y + 1))
        for (const QuadratureNode& b : gaussLegendre(n, x, x + 1)) {
            const auto s = referenceSample(layout, width, height, b.x, a.x);
            if (!s) continue;
            const std::vector<double> basis = referenceBasis(order, s->direction);
            for (std::size_t k = 0; k < count; ++k) out[k] += a.w * b.w * s->jacobian * basis[k];
        }
    return out;
}

std::optional<dvec3> referenceTexelDirection(probe::Layout layout, int width, int height, int x,
                                             int y) {
    const auto s = referenceSample(layout, width, height, x + 0.5, y + 0.5);
    if (!s) return std::nullopt;
    return s->direction;
}

static double cornerArea(double s, double t) {
    // A(s, t) = atan2(s t, sqrt(s^2 + t^2 + 1)) (layout.h).
    return std::atan2(s * t, std::sqrt(s * s + t * t + 1.0));
}

double cubeSolidAngleByQuadrature(double s0, double t0, double s1, double t1) {
    double sum = 0.0;
    for (const QuadratureNode& s : gaussLegendre(24, s0, s1))
        for (const QuadratureNode& t : gaussLegendre(24, t0, t1)) {
            const double rho2 = 1.0 + s.x * s.x + t.x * t.x;
            sum += s.w * t.w / (rho2 * std::sqrt(rho2));
        }
    return sum;
}

// g(u) = integral over v in [v0, v1] inside the disc of f(sqrt(u^2 + v^2)).
static double discColumn(double u, double v0, double v1, double (*f)(double)) {
    const double c = std::sqrt(std::max(0.0, 1.0 - u * u));
    const double lo = std::max(v0, -c), hi = std::min(v1, c);
    if (hi <= lo) return 0.0;
    double sum = 0.0;
    for (const QuadratureNode& v : gaussLegendre(24, lo, hi))
        sum += v.w * f(std::sqrt(u * u + v.x * v.x));
    return sum;
}

double discSolidAngleByQuadrature(double u0, double v0, double u1, double v1,
                                  double (*f)(double r)) {
    // Split [u0, u1] where the circle u^2 + v^2 = 1 crosses v = v0, v = v1, and at u = +-1:
    // inside each piece the column integral is smooth except for a square-root end at
    // u = +-1, which the substitution u = a + (b - a)(3w^2 - 2w^3) smooths out.
    std::vector<double> breaks = {u0, u1, -1.0, 1.0};
    for (double v : {v0, v1})
        if (std::abs(v) < 1.0) {
            breaks.push_back(std::sqrt(1.0 - v * v));
            breaks.push_back(-std::sqrt(1.0 - v * v));
        }
    std::sort(breaks.begin(), breaks.end());
    double total = 0.0;
    for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
        const double a = std::max(breaks[i], u0), b = std::min(breaks[i + 1], u1);
        if (b <= a || b <= -1.0 || a >= 1.0) continue;
        for (const QuadratureNode& w : gaussLegendre(24, 0.0, 1.0)) {
            const double u = a + (b - a) * (3.0 * w.x * w.x - 2.0 * w.x * w.x * w.x);
            const double du = (b - a) * 6.0 * w.x * (1.0 - w.x);
            total += w.w * du * discColumn(u, v0, v1, f);
        }
    }
    return total;
}

double referenceTexelSolidAngle(probe::Layout layout, int width, int height, int x, int y) {
    using probe::Layout;
    if (layout == Layout::Equirect) {
        const double theta0 = kPi * y / double(height), theta1 = kPi * (y + 1) / double(height);
        return 2.0 * kPi / double(width) * (std::cos(theta0) - std::cos(theta1));
    }
    if (layout == Layout::Angular || layout == Layout::MirrorBall) {
        const double half = 0.5 * double(width);
        const double u0 = (x - half) / half, u1 = (x + 1 - half) / half;
        const double v1 = (half - y) / half, v0 = (half - y - 1) / half;
        return discSolidAngleByQuadrature(
            u0, v0, u1, v1, layout == Layout::Angular ? angularJacobian : mirrorBallJacobian);
    }
    for (const FaceCell& c : faceCells(layout, width, height)) {
        if (x < c.x0 || x >= c.x0 + c.size || y < c.y0 || y >= c.y0 + c.size) continue;
        const double f = double(c.size);
        const double s0 = 2.0 * (x - c.x0) / f - 1.0, s1 = 2.0 * (x + 1 - c.x0) / f - 1.0;
        const double t0 = 2.0 * (y - c.y0) / f - 1.0, t1 = 2.0 * (y + 1 - c.y0) / f - 1.0;
        return cornerArea(s0, t0) - cornerArea(s0, t1) - cornerArea(s1, t0) + cornerArea(s1, t1);
    }
    return 0.0;  // an empty cross cell
}

// ---- Environments ----

static bool texelTouchesDisc(int n, int x, int y) {
    const double half = 0.5 * double(n);
    const double u0 = (x - half) / half, u1 = (x + 1 - half) / half;
    const double v1 = (half - y) / half, v0 = (half - y - 1) / half;
    const double u = std::clamp(0.0, u0, u1), v = std::clamp(0.0, v0, v1);
    return u * u + v * v < 1.0;
}

probe::Image renderEnvironment(probe::Layout layout, int width, int height, const Environment& L,
                               int subsamples) {
    probe::Image image(width, height);
    const bool disc = layout == probe::Layout::Angular || layout == probe::Layout::MirrorBall;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            dvec3 sum(0.0);
            double weight = 0.0;
            for (int j = 0; j < subsamples; ++j)
                for (int i = 0; i < subsamples; ++i) {
                    const double px = x + (i + 0.5) / subsamples, py = y + (j + 0.5) / subsamples;
                    const auto s = referenceSample(layout, width, height, px, py);
                    if (!s) continue;
                    sum += L(s->direction) * s->jacobian;
                    weight += s->jacobian;
                }
            dvec3 value(0.0);
            if (weight > 0.0)
                value = sum / weight;
            else if (disc && texelTouchesDisc(width, x, y))
                value = L(dvec3(0.0, 0.0, -1.0));
            float* t = image.texel(x, y);
            t[0] = float(value.x);
            t[1] = float(value.y);
            t[2] = float(value.z);
        }
    return image;
}

std::vector<dvec3> projectByQuadrature(const Environment& L, int order, int nz, int nPhi) {
    std::vector<dvec3> coefficients(std::size_t((order + 1) * (order + 1)), dvec3(0.0));
    for (const SphereNode& node : sphereQuadrature(nz, nPhi)) {
        const dvec3 radiance = L(node.d);
        const std::vector<double> y = referenceBasis(order, node.d);
        for (std::size_t k = 0; k < y.size(); ++k) coefficients[k] += radiance * y[k] * node.w;
    }
    return coefficients;
}

Environment bandLimited(const std::vector<dvec3>& coefficients) {
    int order = 0;
    while (std::size_t((order + 1) * (order + 1)) < coefficients.size()) ++order;
    return [coefficients, order](dvec3 d) {
        const std::vector<double> y = referenceBasis(order, d);
        dvec3 sum(0.0);
        for (std::size_t k = 0; k < coefficients.size(); ++k) sum += coefficients[k] * y[k];
        return sum;
    };
}

// ---- Files ----

std::string sharedProbesDir() {
    const std::filesystem::path dir = std::filesystem::path(PROBE_SHARED_DIR) / "probes";
    return std::filesystem::is_directory(dir) ? dir.string() : std::string();
}

std::vector<std::uint8_t> readFileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in),
                                     std::istreambuf_iterator<char>());
}

}  // namespace probe_test
