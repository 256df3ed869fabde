#include "seed_loop.h"

#include <cmath>
#include <glm/vec3.hpp>
#include <numbers>

#include "probe/sh.h"

namespace probe_bench {

using probe::Layout;
using std::numbers::pi;

std::vector<double> seedTrigLoop(const probe::Image& image, Layout layout) {
    std::vector<double> L(27, 0.0);
    const int w = image.width, h = image.height;
    double Y[probe::kMaxCoefficients];
    auto add = [&](const float* p, glm::dvec3 d, double omega) {
        probe::shEvaluate(2, d, Y);
        for (int k = 0; k < 9; ++k)
            for (int c = 0; c < 3; ++c) L[k * 3 + c] += p[c] * omega * Y[k];
    };
    for (int y = 0; y < h; ++y) {
        const float* row = image.row(y);
        for (int x = 0; x < w; ++x) {
            const float* p = row + 3 * x;
            if (layout == Layout::Equirect) {
                const double phi = 2 * pi * (x + 0.5) / w - pi, theta = pi * (y + 0.5) / h;
                const double omega =
                    (2 * pi / w) * (std::cos(pi * y / h) - std::cos(pi * (y + 1) / h));
                add(p,
                    {-std::cos(phi) * std::sin(theta), std::cos(theta),
                     std::sin(phi) * std::sin(theta)},
                    omega);
            } else if (layout == Layout::Angular) {
                const double u = (x + 0.5 - 0.5 * w) / (0.5 * w),
                             v = (0.5 * h - y - 0.5) / (0.5 * h);
                const double r = std::sqrt(u * u + v * v);
                if (r > 1.0) continue;
                const double theta = pi * r, phi = std::atan2(v, u);
                const double omega =
                    (2.0 / w) * (2.0 / h) * (r > 0 ? pi * std::sin(theta) / r : pi * pi);
                add(p,
                    {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                     std::cos(theta)},
                    omega);
            } else {
                const probe::TexelGeometry g = probe::texelGeometry(layout, w, h, x, y);
                if (g.solidAngle > 0) add(p, g.direction, g.solidAngle);
            }
        }
    }
    return L;
}

}  // namespace probe_bench
