// The SH windows (window.h): deringing a pure directional light leaves E(n) >= 0 on a dense
// set of normals, and is the mildest window that does.
#include "probe/window.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include "probe/irradiance.h"
#include "probe/projection.h"
#include "probe/sh.h"

namespace {

using namespace probe;
using std::numbers::pi;

TEST(Window, DeringingIsNonNegativeOnADirectionalLight) {
    // A pure directional light: one bright texel of a black equirect.
    for (const auto& [x, y] : {std::pair{100, 40}, std::pair{5, 0}, std::pair{300, 127}}) {
        Image im(512, 256);
        float* p = im.texel(x, y);
        p[0] = p[1] = p[2] = 1e6f;
        const RadianceSH L = project(im, Layout::Equirect, 2).radiance;
        const WindowResult w = applyWindow(L, Window::Dering);
        EXPECT_LT(w.minIrradianceBefore, 0.0);  // order 2 rings below zero opposite the light
        // Independent check on a dense Fibonacci set of 20000 normals.
        double minE = INFINITY;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
            const double a = pi * (3.0 - std::sqrt(5.0)) * i;
            const glm::dvec3 e =
                evaluateIrradiance(w.radiance, glm::dvec3(r * std::cos(a), r * std::sin(a), z));
            minE = std::min({minE, e.x, e.y, e.z});
        }
        const double scale = std::abs(w.radiance.L[0].x);
        EXPECT_GE(minE, -1e-9 * scale) << x << "," << y;
        EXPECT_GE(w.minIrradianceAfter, -1e-9 * scale);
        // The mildest window: a slightly weaker one rings below zero again.
        std::array<double, kMaxOrder + 1> weaker;
        for (int l = 0; l <= kMaxOrder; ++l)
            weaker[l] = 1.0 / (1.0 + 0.9 * w.strength * l * l * (l + 1.0) * (l + 1.0));
        RadianceSH Lw = L;
        for (int l = 0; l <= 2; ++l)
            for (int m = -l; m <= l; ++m) Lw.L[shIndex(l, m)] *= weaker[l];
        EXPECT_LT(minimumIrradiance(Lw), 0.0);
    }
}

}  // namespace
