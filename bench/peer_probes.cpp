#include "peer_probes.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "reference.h"

namespace probe_bench {

using glm::dvec3;
using std::numbers::pi;

std::vector<dvec3> bandLimitedCoefficients() {
    return {{6.0, 5.5, 6.5},   {0.3, -0.4, 0.2},   {-0.5, 0.25, 0.35},
            {0.45, 0.3, -0.3}, {0.2, -0.35, 0.4},  {-0.3, 0.2, 0.25},
            {0.4, 0.3, -0.2},  {0.25, -0.45, 0.3}, {-0.35, 0.4, 0.2}};
}

probe::Image bandLimitedImage(probe::Layout layout, int width, int height) {
    const std::vector<dvec3> c = bandLimitedCoefficients();
    const probe_test::Environment L = [c](dvec3 d) {
        const auto y = probe_test::exactOrder2Basis(d);
        dvec3 sum(0.0);
        for (std::size_t k = 0; k < 9; ++k) sum += c[k] * y[k];
        return sum;
    };
    return probe_test::renderEnvironment(layout, width, height, L, 2);
}

Sun standardSun() {
    // Elevation 30 degrees (0.52 rad), azimuth 40 degrees (0.70 rad): projection-bench's sun.
    const dvec3 s(std::cos(0.52) * std::cos(0.70), std::sin(0.52), std::cos(0.52) * std::sin(0.70));
    return {glm::normalize(s), 0.25 * pi / 180.0, 5e4};
}

std::vector<dvec3> sunCoefficients(const Sun& sun) {
    const double c = std::cos(sun.halfAngle);
    // P_0..P_3 at cos a; integral_{c}^{1} P_l = (P_{l-1}(c) - P_{l+1}(c)) / (2l + 1), l >= 1.
    const double P[4] = {1.0, c, 0.5 * (3 * c * c - 1), 0.5 * (5 * c * c * c - 3 * c)};
    const auto y = probe_test::exactOrder2Basis(sun.direction);
    std::vector<dvec3> L(9, dvec3(0.0));
    for (int l = 0; l <= 2; ++l) {
        const double integral = l == 0 ? 1.0 - c : (P[l - 1] - P[l + 1]) / (2 * l + 1);
        for (int m = -l; m <= l; ++m) {
            const int k = l * l + l + m;
            L[std::size_t(k)] = dvec3(sun.radiance * 2 * pi * integral * y[std::size_t(k)]);
        }
    }
    L[0] += dvec3(std::sqrt(4 * pi));  // the sky: 1 everywhere
    return L;
}

namespace {

// Length of [a, b] inside the arc [centre - half, centre + half] taken modulo 2 pi.
double overlap(double a, double b, double centre, double half) {
    double total = 0.0;
    for (int k = -1; k <= 1; ++k) {
        const double lo = centre - half + 2 * pi * k, hi = centre + half + 2 * pi * k;
        total += std::max(0.0, std::min(b, hi) - std::max(a, lo));
    }
    return total;
}

// Solid angle of the equirect texel [phi0, phi1] x [theta0, theta1] inside the cap: the cap
// meets the circle of polar angle theta in |phi - phiS| <= acos(q(theta)), integrated over
// theta by a 2048-point midpoint rule (the integrand's square-root ends cost ~1e-6 relative).
double capArea(double phi0, double phi1, double theta0, double theta1, const Sun& sun, double rho,
               double phiS) {
    constexpr int n = 2048;
    const double cosA = std::cos(sun.halfAngle), dt = (theta1 - theta0) / n;
    double area = 0.0;
    for (int i = 0; i < n; ++i) {
        const double theta = theta0 + (i + 0.5) * dt;
        const double st = std::sin(theta);
        if (st <= 0.0) continue;
        const double q = (cosA - std::cos(theta) * sun.direction.y) / (st * rho);
        if (q >= 1.0) continue;
        const double half = q <= -1.0 ? pi : std::acos(q);
        area += st * overlap(phi0, phi1, phiS, half) * dt;
    }
    return area;
}

}  // namespace

probe::Image sunImage(int width, int height, const Sun& sun) {
    probe::Image image(width, height);
    std::fill(image.rgb.begin(), image.rgb.end(), 1.0f);
    // Paper-frame equirect direction (-cos phi sin theta, cos theta, sin phi sin theta): its
    // dot with s is sin theta rho cos(phi - phiS) + cos theta s.y.
    const dvec3 s = sun.direction;
    const double rho = std::hypot(s.x, s.z), phiS = std::atan2(s.z, -s.x);
    const double thetaS = std::acos(s.y), margin = sun.halfAngle + 2.0 * pi / height;
    const double columnMargin = 2.0 * margin / std::max(1e-3, std::sin(thetaS) - margin);
    for (int y = 0; y < height; ++y) {
        const double theta0 = pi * y / height, theta1 = pi * (y + 1) / height;
        if (theta1 < thetaS - margin || theta0 > thetaS + margin) continue;
        for (int x = 0; x < width; ++x) {
            const double phi0 = 2 * pi * x / width - pi, phi1 = 2 * pi * (x + 1) / width - pi;
            if (overlap(phi0, phi1, phiS, columnMargin) <= 0.0) continue;
            const double omega = (phi1 - phi0) * (std::cos(theta0) - std::cos(theta1));
            const double inside = capArea(phi0, phi1, theta0, theta1, sun, rho, phiS);
            if (inside <= 0.0) continue;
            float* p = image.texel(x, y);
            p[0] = p[1] = p[2] = float(1.0 + sun.radiance * inside / omega);
        }
    }
    return image;
}

}  // namespace probe_bench
