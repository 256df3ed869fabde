// The synthetic sky + sun of the sun tests, with exact answers: a smooth sky that is
// band-limited to l <= 2 (so its SH is known exactly: `skyCoefficients`), plus a disc sun of
// radiance 5e4 and half-angle 0.5 degrees at elevation 30, azimuth 40 degrees (paper frame).
// The sky is rendered with renderEnvironment; the sun is added with dense sub-sampling in the
// texels near it, so that its energy per texel is right to ~0.2% even at 0.7-degree texels.
#pragma once

#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <vector>

#include "probe/image.h"
#include "probe/layout.h"
#include "reference.h"

namespace probe_test {

struct SunDisc {
    dvec3 direction;
    double halfAngle;  // radians
    dvec3 radiance;
};

inline SunDisc standardSun() {
    const double elevation = 30.0 * kPi / 180, azimuth = 40.0 * kPi / 180;
    return {{std::cos(elevation) * std::cos(azimuth), std::sin(elevation),
             std::cos(elevation) * std::sin(azimuth)},
            0.5 * kPi / 180,
            dvec3(5e4)};
}

// What the sun gives a surface facing it: L pi sin^2(alpha) (the cosine-weighted cap).
inline dvec3 sunIrradiance(const SunDisc& s) {
    return s.radiance * kPi * std::sin(s.halfAngle) * std::sin(s.halfAngle);
}

// Brighter toward +Y, bluer above, warmer toward +X; positive everywhere (min ~0.35).
inline std::vector<dvec3> skyCoefficients() {
    return {{3.0, 3.2, 3.6},    {0.8, 0.9, 1.2},    {0.1, 0.05, 0.0},
            {0.3, 0.15, 0.05},  {0.05, 0.04, 0.02}, {-0.05, -0.04, 0.0},
            {-0.3, -0.3, -0.2}, {0.03, 0.02, 0.01}, {0.1, 0.08, 0.05}};
}

inline dvec3 skyRadiance(const std::vector<dvec3>& c, dvec3 d) {
    const std::array<double, 9> Y = exactOrder2Basis(d);
    dvec3 sum(0.0);
    for (std::size_t k = 0; k < 9; ++k) sum += c[k] * Y[k];
    return sum;
}

inline probe::Image renderSky(probe::Layout layout, int width, int height) {
    const std::vector<dvec3> c = skyCoefficients();
    return renderEnvironment(
        layout, width, height, [&](dvec3 d) { return skyRadiance(c, d); }, 2);
}

// Adds the sun's solid-angle average over each texel near it (n x n sub-samples weighted by
// the layout's Jacobian, as renderEnvironment does for the sky).
inline void addSun(probe::Image& image, probe::Layout layout, const SunDisc& sun, int n = 64) {
    const double cosSun = std::cos(sun.halfAngle), near = std::cos(sun.halfAngle + 4.0 * kPi / 180);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const auto centre = referenceTexelDirection(layout, image.width, image.height, x, y);
            if (!centre || glm::dot(glm::normalize(*centre), sun.direction) < near) continue;
            double inside = 0.0, weight = 0.0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const auto s = referenceSample(layout, image.width, image.height,
                                                   x + (i + 0.5) / n, y + (j + 0.5) / n);
                    if (!s) continue;
                    weight += s->jacobian;
                    if (glm::dot(glm::normalize(s->direction), sun.direction) >= cosSun)
                        inside += s->jacobian;
                }
            if (weight <= 0 || inside <= 0) continue;
            float* t = image.texel(x, y);
            for (int c = 0; c < 3; ++c) t[c] += float(sun.radiance[c] * inside / weight);
        }
}

}  // namespace probe_test
