// Numerics of the fast projection (float lanes, SIMD kernels, threads) against the per-texel
// double oracle (GeometrySource::PerTexel: texelGeometry and shEvaluate per texel) and against
// analytic coefficients: suns of 1e5 and 1e7 over a sky, half-float maxima and values near
// FLT_MAX, all-zero images, any thread count bit for bit, the four-lane kernels. The geometry
// tables, the Projector, the windows and the error model have their own tests in tests/core.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "probe/error_model.h"
#include "probe/irradiance.h"
#include "probe/probe.h"
#include "probe/projection.h"
#include "probe/sh.h"
#include "projection_cases.h"

namespace {

using namespace probe;
using probe_test::describe;
using probe_test::LayoutCase;
using probe_test::noiseImage;
using probe_test::perTexelOracle;
using probe_test::sweptShapes;
using std::numbers::pi;

glm::dvec3 oracleStatsMax(const Image& im, Layout layout) {
    ProjectOptions o;
    o.geometry = GeometrySource::PerTexel;
    return project(im, layout, o).stats.max;
}

// Cap of half-angle alpha around s, radiance K, plus a uniform sky of 1 (Funk-Hecke:
// integral over the cap of Y_lm = Y_lm(s) 2 pi integral_{cos alpha}^1 P_l).
RadianceSH analyticSun(glm::dvec3 s, double alpha, double K) {
    RadianceSH L(2);
    const double c = std::cos(alpha);
    const double P[4] = {1.0, c, 0.5 * (3 * c * c - 1), 0.5 * (5 * c * c * c - 3 * c)};
    double Y[kMaxCoefficients];
    shEvaluate(2, s, Y);
    for (int l = 0; l <= 2; ++l) {
        const double integral = l == 0 ? 1.0 - c : (P[l - 1] - P[l + 1]) / (2 * l + 1);
        for (int m = -l; m <= l; ++m)
            L.L[shIndex(l, m)] = glm::dvec3(K * 2 * pi * integral * Y[shIndex(l, m)]);
    }
    L.L[0] += glm::dvec3(std::sqrt(4 * pi));
    return L;
}

Image sunImage(int w, int h, glm::dvec3 s, double alpha, double K) {
    Image im(w, h);
    const double cosAlpha = std::cos(alpha);
    constexpr int n = 32;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = texelGeometry(Layout::Equirect, w, h, x, y).direction;
            double value = 1.0;
            if (glm::dot(d, s) > std::cos(alpha + 4.0 * pi / h)) {
                // Coverage by n x n sub-samples, weighted by the Jacobian sin(theta).
                double in = 0, all = 0;
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) {
                        const double phi = 2 * pi * (x + (i + 0.5) / n) / w - pi;
                        const double theta = pi * (y + (j + 0.5) / n) / h;
                        const glm::dvec3 e(-std::cos(phi) * std::sin(theta), std::cos(theta),
                                           std::sin(phi) * std::sin(theta));
                        all += std::sin(theta);
                        if (glm::dot(e, s) >= cosAlpha) in += std::sin(theta);
                    }
                value += K * in / all;
            }
            float* p = im.texel(x, y);
            p[0] = p[1] = p[2] = float(value);
        }
    return im;
}

TEST(Speed, SunOf1e5And1e7AgainstAnalyticCap) {
    const glm::dvec3 s = glm::normalize(glm::dvec3(0.4, 0.5, 0.7));
    const double alpha = 0.25 * pi / 180;  // a 0.5-degree disc
    for (double K : {1e5, 1e7}) {
        const Image im = sunImage(2048, 1024, s, alpha, K);
        const Projection p = project(im, Layout::Equirect, 2);
        // Numerics: the float lanes against the double oracle on the same pixels.
        EXPECT_LT(relativeCoefficientError(p.radiance, perTexelOracle(im, Layout::Equirect)), 2e-6)
            << K;
        // The rendering of the disc into ~6 texels limits the agreement with the analytic cap.
        EXPECT_LT(relativeCoefficientError(p.radiance, analyticSun(s, alpha, K)), 5e-3) << K;
        // The sky is not lost under the sun: L00 minus the sun's analytic share.
        const double sunL00 = analyticSun(s, alpha, K).L[0].x - std::sqrt(4 * pi);
        EXPECT_NEAR(p.radiance.L[0].x - sunL00, std::sqrt(4 * pi), 5e-3 * sunL00) << K;
    }
}

TEST(Speed, HalfFloatMaximaAndNearFltMax) {
    for (const LayoutCase& s : sweptShapes()) {
        Image im = noiseImage(s.width, s.height);
        // Half-float maxima everywhere on one row, FLT_MAX/2 on a few texels elsewhere.
        for (int x = 0; x < s.width; ++x) {
            float* p = im.texel(x, s.height / 2);
            p[0] = p[1] = p[2] = 65504.0f;
        }
        Image big = im;
        for (int x = 0; x < s.width; x += 3) {
            float* p = big.texel(x, 0);
            p[0] = FLT_MAX / 2, p[1] = FLT_MAX / 4, p[2] = FLT_MAX / 2;
        }
        for (const Image* image : {&im, &big}) {
            const Projection p = project(*image, s.layout, 2);
            const RadianceSH q = perTexelOracle(*image, s.layout);
            for (const auto& v : p.radiance.L) {
                EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))
                    << describe(s);
            }
            EXPECT_LT(relativeCoefficientError(p.radiance, q), 2e-6) << describe(s);
            EXPECT_TRUE(std::isfinite(p.stats.max.x) && std::isfinite(p.stats.mean.x))
                << describe(s);
        }
    }
}

TEST(Speed, AllZeroImages) {
    for (const LayoutCase& s : sweptShapes()) {
        const Image im(s.width, s.height);
        const Projection p = project(im, s.layout, 2);
        for (const auto& v : p.radiance.L) EXPECT_EQ(v, glm::dvec3(0.0)) << describe(s);
        if (p.stats.texels > 0) {
            EXPECT_EQ(p.stats.min, glm::dvec3(0.0));
            EXPECT_EQ(p.stats.max, glm::dvec3(0.0));
            EXPECT_EQ(p.stats.mean, glm::dvec3(0.0));
        }
    }
}

TEST(Speed, ThreadCountIndependenceBitForBit) {
    for (const LayoutCase& s : sweptShapes()) {
        const Image im = noiseImage(s.width, s.height, 99);
        for (int order : {1, 2, 4}) {
            ProjectOptions o;
            o.order = order;
            o.threads = 1;
            const Projection a = project(im, s.layout, o);
            for (int threads : {2, 3, 8, 0}) {
                o.threads = threads;
                const Projection b = project(im, s.layout, o);
                EXPECT_EQ(0, std::memcmp(a.radiance.L.data(), b.radiance.L.data(),
                                         sizeof(glm::dvec3) * a.radiance.L.size()))
                    << describe(s) << " threads " << threads;
                EXPECT_EQ(a.stats.peakDirection, b.stats.peakDirection) << describe(s);
                EXPECT_EQ(a.stats.min, b.stats.min) << describe(s);
                EXPECT_EQ(a.stats.max, b.stats.max) << describe(s);
                EXPECT_EQ(a.stats.mean, b.stats.mean) << describe(s);
            }
        }
    }
}

TEST(Speed, FourLaneKernelsAgreeWithTheOracle) {
    // The SSE2 kernels (what a CPU without AVX2 runs), whatever this CPU has.
    for (const LayoutCase& s : sweptShapes()) {
        const Image im = noiseImage(s.width, s.height, 11);
        ProjectOptions o;
        o.lanes = 4;
        const Projection p = project(im, s.layout, o);
        EXPECT_LT(relativeCoefficientError(p.radiance, perTexelOracle(im, s.layout)), 2e-6)
            << describe(s);
        o.threads = 3;
        const Projection q = project(im, s.layout, o);
        EXPECT_EQ(0, std::memcmp(p.radiance.L.data(), q.radiance.L.data(), sizeof(glm::dvec3) * 9))
            << describe(s);
        EXPECT_EQ(p.stats.max, oracleStatsMax(im, s.layout)) << describe(s);
    }
}

}  // namespace
