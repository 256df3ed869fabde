// The integral of the SH basis over one texel of a cube face or of a disc, by Gauss-Legendre
// rules sized from where the integrand stops being analytic (texel_basis.h).
//
// A rule of n nodes on [-1, 1] integrates a function analytic inside the Bernstein ellipse
// of parameter rho with an error ~ rho^(-2n), rho = |z + sqrt(z^2 - 1)| for the nearest
// singularity z. The integrands here:
//  - cube face: Y_k((s, t, 1)/rho) rho^-3, rho^2 = 1 + s^2 + t^2, singular at s = +-i
//    sqrt(1 + t^2): far from every texel but the largest, so a few nodes a side;
//  - angular map: Y_k(sin(pi r) u/r, sin(pi r) v/r, cos(pi r)) pi sin(pi r)/r, an entire
//    function: only the rim clips it;
//  - mirror ball: Y_k(2 nz u, 2 nz v, 2 nz^2 - 1) 4, nz = sqrt(1 - u^2 - v^2): a square root
//    that vanishes on the rim.
// A texel the rim crosses, or a mirror-ball texel close to it, is integrated with the rim's
// own variable inside (the inner integral runs to the rim; for the mirror ball over the angle
// psi of v = c sin psi, c = sqrt(1 - u^2), where nz = c cos psi and the integrand is a
// trigonometric polynomial) and the other outside, split where the rim crosses the texel's
// edges (the inner limits change form there), graded geometrically towards such a crossing
// just beyond an end, and smoothed by p = a + (b - a)(3 w^2 - 2 w^3), which turns the square
// roots at the ends of a piece into analytic functions of w.
#include "texel_basis.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <glm/vec3.hpp>
#include <limits>
#include <numbers>
#include <vector>

#include "probe/sh.h"
#include "projection_lanes.h"
#include "quadrature.h"

namespace probe::detail {

namespace {

using std::numbers::pi;

// Nodes for a rule on an interval whose nearest singularity is at z (the interval mapped to
// [-1, 1]): rho^(-2n) below 10^-digits, at least `least`, at most 48.
int nodesForSingularity(std::complex<double> z, int least, int digits) {
    const std::complex<double> root = std::sqrt(z - 1.0) * std::sqrt(z + 1.0);
    const double rho = std::max(std::abs(z + root), std::abs(z - root));
    if (!(rho > 1.0 + 1e-9)) return 48;
    // The rule's error is C rho^(-2n) with C of order one: one node more where every digit
    // counts (double tables).
    const int n = int(std::ceil(digits / (2.0 * std::log10(rho)))) + (digits > 12 ? 1 : 0);
    return std::clamp(n, least, 48);
}

// Y_k(d) for k < (order + 1)^2: the kernels' unrolled construction of the basis (the same
// values as shEvaluate, projection_lanes.h), chosen once per order.
using BasisFunction = void (*)(const glm::dvec3&, double*);
template <int Order>
void basisOf(const glm::dvec3& d, double* Y) {
    basis<double, Order>(d.x, d.y, d.z, normTable<double>(), Y);
}
BasisFunction basisFunction(int order) {
    switch (order) {
        case 0: return basisOf<0>;
        case 1: return basisOf<1>;
        case 2: return basisOf<2>;
        case 3: return basisOf<3>;
        default: return basisOf<4>;
    }
}

// Sums weight x Y_k(d) into out.
struct BasisSum {
    int order, K;
    double* out;
    BasisFunction Y = basisFunction(order);
    void add(double weight, const glm::dvec3& d) const {
        double y[kMaxCoefficients];
        Y(d, y);
        for (int k = 0; k < K; ++k) out[k] += weight * y[k];
    }
};

// Direction and Jacobian (dOmega = J du dv) at disc point (u, v); for the mirror ball, nz is
// the normal's z, sqrt(1 - u^2 - v^2), given by the caller in the form it has.
void discPoint(bool angular, double u, double v, double nz, glm::dvec3& d, double& J) {
    if (angular) {
        const double r = std::sqrt(u * u + v * v);
        const double s = r < 1e-9 ? pi * (1.0 - pi * pi * r * r / 6.0) : std::sin(pi * r) / r;
        d = {s * u, s * v, std::cos(pi * r)};
        J = pi * s;
    } else {
        d = {2.0 * nz * u, 2.0 * nz * v, 2.0 * nz * nz - 1.0};
        J = 4.0;
    }
}

// The tensor rule over a texel inside the disc.
void discInterior(bool angular, double u0, double v0, double u1, double v1, int nu, int nv,
                  const BasisSum& sum) {
    const GaussRule &ru = gaussRule(nu), &rv = gaussRule(nv);
    const double hu = 0.5 * (u1 - u0), hv = 0.5 * (v1 - v0);
    const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
    for (int i = 0; i < ru.n; ++i) {
        const double u = um + hu * ru.x[i];
        for (int j = 0; j < rv.n; ++j) {
            const double v = vm + hv * rv.x[j];
            glm::dvec3 d;
            double J;
            discPoint(angular, u, v, std::sqrt(std::max(0.0, 1.0 - u * u - v * v)), d, J);
            sum.add(hu * hv * ru.w[i] * rv.w[j] * J, d);
        }
    }
}

// The part of a texel inside the disc, outer variable p in [p0, p1], inner q in [q0, q1];
// `swap`: p is v and q is u (the rim crosses the texel along u).
struct RimIntegral {
    bool angular, swap;
    double q0, q1;
    int order, digits;
    const BasisSum& sum;
    std::vector<double> singular;  // where the inner limits change form, and p = +-1

    double tolerance() const { return std::pow(10.0, -digits); }

    // The inner integral at p, times `weight`.
    void inner(double p, double weight) const {
        const double c = std::sqrt(std::max(0.0, 1.0 - p * p));
        const double lo = std::max(q0, -c), hi = std::min(q1, c);
        if (!(hi > lo)) return;
        glm::dvec3 d;
        double J;
        if (angular) {
            const GaussRule& r =
                gaussRule(gaussNodesForFrequency(order + 1, pi * (hi - lo), tolerance()) + 1);
            const double h = 0.5 * (hi - lo), m = 0.5 * (hi + lo);
            for (int i = 0; i < r.n; ++i) {
                const double q = m + h * r.x[i];
                discPoint(true, swap ? q : p, swap ? p : q, 0.0, d, J);
                sum.add(weight * h * r.w[i] * J, d);
            }
            return;
        }
        const double a = std::asin(std::clamp(lo / c, -1.0, 1.0)),
                     b = std::asin(std::clamp(hi / c, -1.0, 1.0));
        const GaussRule& r =
            gaussRule(std::max(order + 3, gaussNodesForFrequency(2 * order + 2, b - a, tolerance()) + 1));
        const double h = 0.5 * (b - a), m = 0.5 * (a + b);
        for (int i = 0; i < r.n; ++i) {
            const double psi = m + h * r.x[i];
            const double q = c * std::sin(psi), nz = c * std::cos(psi);
            discPoint(false, swap ? q : p, swap ? p : q, nz, d, J);
            sum.add(weight * h * r.w[i] * nz * J, d);  // dq = c cos psi dpsi = nz dpsi
        }
    }

    // One piece without a singular point inside or just beyond its ends.
    void piece(double a, double b) const {
        const double L = b - a;
        const GaussRule& r =
            gaussRule(std::max(digits > 12 ? 20 : 12,
                               gaussNodesForFrequency(2 * order + 2, pi * L, tolerance()) + 8));
        for (int i = 0; i < r.n; ++i) {
            const double w = 0.5 + 0.5 * r.x[i];
            const double p = a + L * w * w * (3.0 - 2.0 * w);
            inner(p, 0.5 * r.w[i] * 6.0 * L * w * (1.0 - w));
        }
    }

    // [a, b], split off geometrically towards a singular point just beyond either end, so that
    // every piece is at least as far from the nearest singularity as it is long. The angular
    // map's inner integrand is entire and its limits change form only at the cuts: no grading.
    void graded(double a, double b) const {
        for (int guard = 0; guard < 200 && !angular; ++guard) {
            const double L = b - a, tiny = 1e-13 * L;
            double left = std::numeric_limits<double>::infinity(), right = left;
            for (double s : singular) {
                if (s < a - tiny) left = std::min(left, a - s);
                if (s > b + tiny) right = std::min(right, s - b);
            }
            if (std::min(left, right) >= L) break;
            if (left <= right) {
                piece(a, a + left);
                a += left;
            } else {
                piece(b - right, b);
                b -= right;
            }
        }
        piece(a, b);
    }

    void integrate(double p0, double p1) const {
        const double a = std::max(p0, -1.0), b = std::min(p1, 1.0);
        if (!(b > a)) return;
        std::vector<double> cuts = {a, b};
        for (double s : singular)
            if (s > a && s < b) cuts.push_back(s);
        std::sort(cuts.begin(), cuts.end());
        for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
            if (cuts[i + 1] > cuts[i]) graded(cuts[i], cuts[i + 1]);
    }
};

}  // namespace

void cubeTexelBasis(int order, int digits, int size, int column, int row, double* out) {
    const double d = 2.0 / size;
    const double s0 = -1.0 + column * d, t0 = -1.0 + row * d, s1 = s0 + d, t1 = t0 + d;
    const int K = coefficientCount(order);
    std::fill(out, out + K, 0.0);
    const BasisSum sum{order, K, out};
    const double hs = 0.5 * (s1 - s0), ht = 0.5 * (t1 - t0);
    const double sm = 0.5 * (s0 + s1), tm = 0.5 * (t0 + t1);
    const auto nearestToZero = [](double a, double b) {
        return a <= 0.0 && b >= 0.0 ? 0.0 : std::min(std::abs(a), std::abs(b));
    };
    // In s: singular at s = +-i sqrt(1 + t^2), nearest for the smallest |t| of the texel.
    const double ys = std::sqrt(1.0 + std::pow(nearestToZero(t0, t1), 2));
    const double yt = std::sqrt(1.0 + std::pow(nearestToZero(s0, s1), 2));
    const int least = digits > 12 ? order + 2 : 2;
    // The numerator's degree (order) adds to the nodes a double table needs.
    const int extra = digits > 12 ? order / 2 : 0;
    const GaussRule& rs = gaussRule(nodesForSingularity({-sm / hs, ys / hs}, least, digits) + extra);
    const GaussRule& rt = gaussRule(nodesForSingularity({-tm / ht, yt / ht}, least, digits) + extra);
    for (int i = 0; i < rs.n; ++i) {
        const double s = sm + hs * rs.x[i];
        for (int j = 0; j < rt.n; ++j) {
            const double t = tm + ht * rt.x[j];
            const double len2 = 1.0 + s * s + t * t, len = std::sqrt(len2);
            sum.add(hs * ht * rs.w[i] * rt.w[j] / (len2 * len), glm::dvec3(s, t, 1.0) / len);
        }
    }
}

void discTexelBasis(Layout kind, int order, int digits, int N, int x, int y, double* out) {
    const double hN = 0.5 * N;
    const double u0 = (x - hN) / hN, u1 = (x + 1 - hN) / hN;
    const double v0 = (hN - y - 1) / hN, v1 = (hN - y) / hN;
    const int K = coefficientCount(order);
    std::fill(out, out + K, 0.0);
    const BasisSum sum{order, K, out};
    const bool angular = kind == Layout::Angular;
    const auto nearest = [](double a, double b) {
        return a <= 0.0 && b >= 0.0 ? 0.0 : std::min(std::abs(a), std::abs(b));
    };
    const double nu = nearest(u0, u1), nv = nearest(v0, v1);
    if (nu * nu + nv * nv >= 1.0) return;  // outside the disc
    const double fu = std::max(std::abs(u0), std::abs(u1)), fv = std::max(std::abs(v0), std::abs(v1));
    const bool inside = fu * fu + fv * fv <= 1.0;
    if (inside && angular) {
        const int n = gaussNodesForFrequency(order + 1, pi * (u1 - u0), std::pow(10.0, -digits), 2);
        return discInterior(true, u0, v0, u1, v1, n, n, sum);
    }
    if (inside && fu * fu + fv * fv < 1.0) {
        // In u: singular at u = +-sqrt(1 - v^2), nearest for the largest |v| of the texel.
        const double hu = 0.5 * (u1 - u0), hv = 0.5 * (v1 - v0);
        const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
        const double su = std::sqrt(1.0 - fv * fv), sv = std::sqrt(1.0 - fu * fu);
        const int least = digits > 12 ? 2 * order + 2 : 2;
        const int nU = std::max(nodesForSingularity({(su - um) / hu, 0.0}, least, digits),
                                nodesForSingularity({(-su - um) / hu, 0.0}, least, digits));
        const int nV = std::max(nodesForSingularity({(sv - vm) / hv, 0.0}, least, digits),
                                nodesForSingularity({(-sv - vm) / hv, 0.0}, least, digits));
        if (nU <= 16 && nV <= 16) return discInterior(false, u0, v0, u1, v1, nU, nV, sum);
    }
    // The rim's variable inside: u where the texel lies more across u than across v.
    const bool swap = std::abs(u0 + u1) > std::abs(v0 + v1);
    RimIntegral rim{angular, swap, swap ? u0 : v0, swap ? u1 : v1, order, digits, sum, {-1.0, 1.0}};
    for (double q : {rim.q0, rim.q1})
        if (std::abs(q) < 1.0) {
            rim.singular.push_back(std::sqrt(1.0 - q * q));
            rim.singular.push_back(-std::sqrt(1.0 - q * q));
        }
    rim.integrate(swap ? v0 : u0, swap ? v1 : u1);
}

}  // namespace probe::detail
