// Stability of the fast projection against the per-texel double oracle (GeometrySource::
// PerTexel: texelGeometry and shEvaluate per texel, the seed's way) and against analytic
// coefficients: extreme dynamic range, tiny images, layout edges, thread counts, windows.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "probe/decode.h"
#include "probe/error_model.h"
#include "probe/irradiance.h"
#include "probe/layout.h"
#include "probe/probe.h"
#include "probe/projection.h"
#include "probe/sh.h"
#include "probe/window.h"

namespace {

using namespace probe;
using std::numbers::pi;

RadianceSH oracle(const Image& im, Layout layout, int order = 2) {
    ProjectOptions o;
    o.order = order;
    o.geometry = GeometrySource::PerTexel;
    o.precision = SumPrecision::Double;
    return project(im, layout, o).radiance;
}

Image noise(int w, int h, std::uint32_t seed = 7) {
    Image im(w, h);
    for (float& v : im.rgb) {
        seed ^= seed << 13, seed ^= seed >> 17, seed ^= seed << 5;
        v = float(seed >> 8) / 16777216.0f;
    }
    return im;
}

glm::dvec3 oracleStatsMax(const Image& im, Layout layout) {
    ProjectOptions o;
    o.geometry = GeometrySource::PerTexel;
    return project(im, layout, o).stats.max;
}

struct Shape {
    Layout layout;
    int w, h;
};

const std::vector<Shape>& shapes() {
    static const std::vector<Shape> s = {
        {Layout::Equirect, 2, 1},     {Layout::Equirect, 6, 3},     {Layout::Equirect, 130, 65},
        {Layout::Equirect, 512, 256}, {Layout::Angular, 1, 1},      {Layout::Angular, 2, 2},
        {Layout::Angular, 33, 33},    {Layout::Angular, 300, 300},  {Layout::MirrorBall, 1, 1},
        {Layout::MirrorBall, 65, 65}, {Layout::MirrorBall, 258, 258}, {Layout::Cross, 4, 3},
        {Layout::Cross, 60, 45},      {Layout::Cross, 45, 60},      {Layout::Strip, 6, 1},
        {Layout::Strip, 90, 15},      {Layout::Strip, 16, 96},      {Layout::Faces, 78, 13},
    };
    return s;
}

std::string name(const Shape& s) {
    return std::string(layoutName(s.layout)) + " " + std::to_string(s.w) + "x" + std::to_string(s.h);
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
        for (int m = -l; m <= l; ++m) L.L[shIndex(l, m)] = glm::dvec3(K * 2 * pi * integral * Y[shIndex(l, m)]);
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
        EXPECT_LT(relativeCoefficientError(p.radiance, oracle(im, Layout::Equirect)), 2e-6) << K;
        // The rendering of the disc into ~6 texels limits the agreement with the analytic cap.
        EXPECT_LT(relativeCoefficientError(p.radiance, analyticSun(s, alpha, K)), 5e-3) << K;
        // The sky is not lost under the sun: L00 minus the sun's analytic share.
        const double sunL00 = analyticSun(s, alpha, K).L[0].x - std::sqrt(4 * pi);
        EXPECT_NEAR(p.radiance.L[0].x - sunL00, std::sqrt(4 * pi), 5e-3 * sunL00) << K;
    }
}

TEST(Speed, AgreesWithTheOracleOnEveryShape) {
    for (const Shape& s : shapes()) {
        const Image im = noise(s.w, s.h);
        for (int order : {0, 2, 4}) {
            ProjectOptions o;
            o.order = order;
            const Projection p = project(im, s.layout, o);
            ProjectOptions po = o;
            po.geometry = GeometrySource::PerTexel;
            const Projection q = project(im, s.layout, po);
            EXPECT_LT(relativeCoefficientError(p.radiance, q.radiance), 2e-6) << name(s) << " order " << order;
            EXPECT_EQ(p.stats.texels, q.stats.texels) << name(s);
            EXPECT_NEAR(p.stats.solidAngleSum, q.stats.solidAngleSum, 1e-9) << name(s);
            EXPECT_EQ(p.stats.min, q.stats.min) << name(s);
            EXPECT_EQ(p.stats.max, q.stats.max) << name(s);
        }
    }
}

// A single bright texel anywhere: L_lm = L omega Y_lm(d) of that texel.
void expectSingleTexel(Layout layout, int w, int h, int x, int y, const std::string& where) {
    const TexelGeometry g = texelGeometry(layout, w, h, x, y);
    Image im(w, h);
    float* p = im.texel(x, y);
    p[0] = 1000.0f, p[1] = 2000.0f, p[2] = 3000.0f;
    const Projection proj = project(im, layout, 2);
    double Y[kMaxCoefficients];
    shEvaluate(2, g.direction, Y);
    RadianceSH expected(2);
    for (int k = 0; k < 9; ++k) expected.L[k] = glm::dvec3(1000, 2000, 3000) * g.solidAngle * Y[k];
    if (g.solidAngle <= 0) {
        for (const auto& v : proj.radiance.L) EXPECT_EQ(v, glm::dvec3(0.0)) << where;
        return;
    }
    // Relative 2e-6 (float lanes), or 1e-14 sr absolute: the exact solid angle of a rim sliver
    // (~1e-10 sr) comes out of Green's theorem with ~1e-15 sr of round-off, mirrored or not.
    double err = 0, mag = 0;
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c) {
            err = std::max(err, std::abs(proj.radiance.L[k][c] - expected.L[k][c]));
            mag = std::max(mag, std::abs(expected.L[k][c]));
        }
    EXPECT_LT(err, 2e-6 * mag + 3000 * 1e-14) << where;
    EXPECT_NEAR(proj.stats.peakLuminance, 0.2126 * 1000 + 0.7152 * 2000 + 0.0722 * 3000, 1e-9) << where;
    EXPECT_LT(glm::length(proj.stats.peakDirection - g.direction), 1e-12) << where;
}

TEST(Speed, SingleTexels) {
    for (const Shape& s : shapes()) {
        const int xs[] = {0, s.w / 2, s.w - 1}, ys[] = {0, s.h / 2, s.h - 1};
        for (int x : xs)
            for (int y : ys) expectSingleTexel(s.layout, s.w, s.h, x, y, name(s) + " texel " + std::to_string(x) + "," + std::to_string(y));
    }
}

TEST(Speed, TinyImages) {
    for (const Shape& s : {Shape{Layout::Equirect, 2, 1}, Shape{Layout::Angular, 1, 1},
                           Shape{Layout::MirrorBall, 1, 1}, Shape{Layout::Strip, 6, 1}, Shape{Layout::Strip, 1, 6}}) {
        Image im(s.w, s.h);
        for (float& v : im.rgb) v = 2.0f;
        const Projection p = project(im, s.layout, 2);
        const RadianceSH q = oracle(im, s.layout);
        EXPECT_LT(relativeCoefficientError(p.radiance, q), 1e-6) << name(s);
        // A white furnace: L00 = 2 x the solid angle covered / sqrt(4 pi)... = 2 sum(omega) Y00.
        EXPECT_NEAR(p.radiance.L[0].x, 2.0 * p.stats.solidAngleSum * shNormalization(0, 0), 1e-6) << name(s);
    }
}

TEST(Speed, PoleRowsCubeSeamsAndDiscRims) {
    // Pole rows of the equirect.
    for (int w : {64, 130, 2048}) {
        const int h = w / 2;
        for (int x : {0, 1, w / 3, w - 1}) {
            expectSingleTexel(Layout::Equirect, w, h, x, 0, "north pole row");
            expectSingleTexel(Layout::Equirect, w, h, x, h - 1, "south pole row");
        }
    }
    // Cube face seams: the first and last rows and columns of every cell.
    for (const Shape& s : {Shape{Layout::Cross, 64, 48}, Shape{Layout::Cross, 48, 64}, Shape{Layout::Strip, 96, 16},
                           Shape{Layout::Strip, 17, 102}}) {
        const int F = s.layout == Layout::Strip ? std::min(s.w, s.h) : (s.w > s.h ? s.w / 4 : s.w / 3);
        for (int y = 0; y < s.h; y += F)
            for (int x = 0; x < s.w; x += F)
                for (int dx : {0, F - 1})
                    for (int dy : {0, F - 1}) expectSingleTexel(s.layout, s.w, s.h, x + dx, y + dy, name(s) + " seam");
    }
    // The rim of the angular map and of the mirror ball, even and odd sizes.
    for (Layout l : {Layout::Angular, Layout::MirrorBall})
        for (int N : {64, 65, 300}) {
            for (int y = 0; y < N; ++y) {
                // The outermost texels of row y on both sides that see a direction.
                int first = -1, last = -1;
                for (int x = 0; x < N; ++x)
                    if (texelGeometry(l, N, N, x, y).solidAngle > 0) {
                        if (first < 0) first = x;
                        last = x;
                    }
                if (first < 0) continue;
                if (y % 7 == 0 || y == 0 || y == N - 1) {
                    expectSingleTexel(l, N, N, first, y, "rim left");
                    expectSingleTexel(l, N, N, last, y, "rim right");
                }
            }
        }
}

TEST(Speed, HalfFloatMaximaAndNearFltMax) {
    for (const Shape& s : shapes()) {
        Image im = noise(s.w, s.h);
        // Half-float maxima everywhere on one row, FLT_MAX/2 on a few texels elsewhere.
        for (int x = 0; x < s.w; ++x) {
            float* p = im.texel(x, s.h / 2);
            p[0] = p[1] = p[2] = 65504.0f;
        }
        Image big = im;
        for (int x = 0; x < s.w; x += 3) {
            float* p = big.texel(x, 0);
            p[0] = FLT_MAX / 2, p[1] = FLT_MAX / 4, p[2] = FLT_MAX / 2;
        }
        for (const Image* image : {&im, &big}) {
            const Projection p = project(*image, s.layout, 2);
            const RadianceSH q = oracle(*image, s.layout);
            for (const auto& v : p.radiance.L) {
                EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) << name(s);
            }
            EXPECT_LT(relativeCoefficientError(p.radiance, q), 2e-6) << name(s);
            EXPECT_TRUE(std::isfinite(p.stats.max.x) && std::isfinite(p.stats.mean.x)) << name(s);
        }
    }
}

TEST(Speed, AllZeroImages) {
    for (const Shape& s : shapes()) {
        const Image im(s.w, s.h);
        const Projection p = project(im, s.layout, 2);
        for (const auto& v : p.radiance.L) EXPECT_EQ(v, glm::dvec3(0.0)) << name(s);
        if (p.stats.texels > 0) {
            EXPECT_EQ(p.stats.min, glm::dvec3(0.0));
            EXPECT_EQ(p.stats.max, glm::dvec3(0.0));
            EXPECT_EQ(p.stats.mean, glm::dvec3(0.0));
        }
        ProbeOptions o;
        o.layout = s.layout;
        o.window = Window::Dering;
        const ProbeResult r = analyzeImage(im, o);
        for (int order = 0; order <= kMaxOrder; ++order) {
            EXPECT_TRUE(std::isfinite(r.stats.irradianceError.byOrder[order].mean)) << name(s);
            EXPECT_TRUE(std::isfinite(r.stats.irradianceError.byOrder[order].max)) << name(s);
        }
        EXPECT_EQ(r.stats.minIrradianceAfter, 0.0) << name(s);
    }
}

TEST(Speed, ThreadCountIndependenceBitForBit) {
    for (const Shape& s : shapes()) {
        const Image im = noise(s.w, s.h, 99);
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
                    << name(s) << " threads " << threads;
                EXPECT_EQ(a.stats.peakDirection, b.stats.peakDirection) << name(s);
                EXPECT_EQ(a.stats.min, b.stats.min) << name(s);
                EXPECT_EQ(a.stats.max, b.stats.max) << name(s);
                EXPECT_EQ(a.stats.mean, b.stats.mean) << name(s);
            }
        }
    }
}

TEST(Speed, FourLaneKernelsAgreeWithTheOracle) {
    // The SSE2 kernels (what a CPU without AVX2 runs), whatever this CPU has.
    for (const Shape& s : shapes()) {
        const Image im = noise(s.w, s.h, 11);
        ProjectOptions o;
        o.lanes = 4;
        const Projection p = project(im, s.layout, o);
        EXPECT_LT(relativeCoefficientError(p.radiance, oracle(im, s.layout)), 2e-6) << name(s);
        o.threads = 3;
        const Projection q = project(im, s.layout, o);
        EXPECT_EQ(0, std::memcmp(p.radiance.L.data(), q.radiance.L.data(), sizeof(glm::dvec3) * 9)) << name(s);
        EXPECT_EQ(p.stats.max, oracleStatsMax(im, s.layout)) << name(s);
    }
}

TEST(Speed, StreamingRowsInAnyBlocksIsBitIdentical) {
    for (const Shape& s : shapes()) {
        const Image im = noise(s.w, s.h, 5);
        const Projection whole = project(im, s.layout, 2);
        for (int block : {1, 3, 8, 13}) {
            Projector p(s.layout, s.w, s.h, {});
            for (int y = 0; y < s.h; y += block)
                p.addRows(y, std::min(block, s.h - y), im.row(y));
            const Projection streamed = p.finish();
            EXPECT_EQ(0, std::memcmp(whole.radiance.L.data(), streamed.radiance.L.data(), sizeof(glm::dvec3) * 9))
                << name(s) << " block " << block;
        }
    }
}

TEST(Speed, DeringingIsNonNegativeOnADirectionalLight) {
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
            const glm::dvec3 e = evaluateIrradiance(w.radiance, glm::dvec3(r * std::cos(a), r * std::sin(a), z));
            minE = std::min({minE, e.x, e.y, e.z});
        }
        const double scale = std::abs(w.radiance.L[0].x);
        EXPECT_GE(minE, -1e-9 * scale) << x << "," << y;
        EXPECT_GE(w.minIrradianceAfter, -1e-9 * scale);
        // The mildest window: a slightly weaker one rings below zero again.
        std::array<double, kMaxOrder + 1> weaker;
        for (int l = 0; l <= kMaxOrder; ++l) weaker[l] = 1.0 / (1.0 + 0.9 * w.strength * l * l * (l + 1.0) * (l + 1.0));
        RadianceSH Lw = L;
        for (int l = 0; l <= 2; ++l)
            for (int m = -l; m <= l; ++m) Lw.L[shIndex(l, m)] *= weaker[l];
        EXPECT_LT(minimumIrradiance(Lw), 0.0);
    }
}

TEST(Speed, ToleranceEstimateBoundsTheActualErrorOnTheRealProbes) {
    const std::string dir = std::string(PROBE_SHARED_DIR) + "/probes";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no real probes at " << dir << " (../shared/probes is absent)";
    int checked = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if ((ext != ".hdr" && ext != ".exr") || e.path().string().find("_cube") != std::string::npos) continue;
        std::ifstream in(e.path(), std::ios::binary);
        const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const Decoded d = decodeImage(bytes, {});
        const Layout layout = chooseLayout(std::nullopt, d.image.width, d.image.height).layout;
        const Projection full = project(d.image, layout, 2);
        for (double tol : {3e-2, 1e-2, 1e-3, 1e-4}) {
            const ToleranceResult t = projectWithTolerance(d.image, layout, tol, {});
            const double actual = relativeCoefficientError(t.projection.radiance, full.radiance);
            EXPECT_LE(actual, t.estimate + 1e-6) << e.path() << " tolerance " << tol << " level " << t.level;
            EXPECT_LE(t.estimate, tol) << e.path();
            ++checked;
        }
    }
    EXPECT_GT(checked, 0);
}

}  // namespace
