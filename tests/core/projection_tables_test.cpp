// The projection's geometry tables (core/src/projection_tables.cpp: per-layout texel
// directions, solid angles and basis factors, cached) against the per-texel double oracle,
// which takes texelGeometry and shEvaluate texel by texel: every shape, single bright texels
// anywhere, tiny images, pole rows, cube seams and disc rims.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "probe/error_model.h"
#include "probe/layout.h"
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

TEST(ProjectionTables, AgreesWithTheOracleOnEveryShape) {
    for (const LayoutCase& s : sweptShapes()) {
        const Image im = noiseImage(s.width, s.height);
        for (int order : {0, 2, 4}) {
            ProjectOptions o;
            o.order = order;
            const Projection p = project(im, s.layout, o);
            ProjectOptions po = o;
            po.geometry = GeometrySource::PerTexel;
            const Projection q = project(im, s.layout, po);
            EXPECT_LT(relativeCoefficientError(p.radiance, q.radiance), 2e-6)
                << describe(s) << " order " << order;
            EXPECT_EQ(p.stats.texels, q.stats.texels) << describe(s);
            EXPECT_NEAR(p.stats.solidAngleSum, q.stats.solidAngleSum, 1e-9) << describe(s);
            EXPECT_EQ(p.stats.min, q.stats.min) << describe(s);
            EXPECT_EQ(p.stats.max, q.stats.max) << describe(s);
        }
    }
}

// A single bright texel anywhere: L_lm = L times the integral of Y_lm over the texel, which the
// per-texel oracle takes without the tables.
void expectSingleTexel(Layout layout, int w, int h, int x, int y, const std::string& where) {
    const TexelGeometry g = texelGeometry(layout, w, h, x, y);
    Image im(w, h);
    float* p = im.texel(x, y);
    p[0] = 1000.0f, p[1] = 2000.0f, p[2] = 3000.0f;
    const Projection proj = project(im, layout, 2);
    const RadianceSH expected = perTexelOracle(im, layout, 2);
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
    EXPECT_NEAR(proj.stats.peakLuminance, 0.2126 * 1000 + 0.7152 * 2000 + 0.0722 * 3000, 1e-9)
        << where;
    EXPECT_LT(glm::length(proj.stats.peakDirection - g.direction), 1e-12) << where;
}

TEST(ProjectionTables, SingleTexels) {
    for (const LayoutCase& s : sweptShapes()) {
        const int xs[] = {0, s.width / 2, s.width - 1}, ys[] = {0, s.height / 2, s.height - 1};
        for (int x : xs)
            for (int y : ys)
                expectSingleTexel(
                    s.layout, s.width, s.height, x, y,
                    describe(s) + " texel " + std::to_string(x) + "," + std::to_string(y));
    }
}

TEST(ProjectionTables, TinyImages) {
    for (const LayoutCase& s :
         {LayoutCase{Layout::Equirect, 2, 1}, LayoutCase{Layout::Angular, 1, 1},
          LayoutCase{Layout::MirrorBall, 1, 1}, LayoutCase{Layout::Strip, 6, 1},
          LayoutCase{Layout::Strip, 1, 6}}) {
        Image im(s.width, s.height);
        for (float& v : im.rgb) v = 2.0f;
        const Projection p = project(im, s.layout, 2);
        const RadianceSH q = perTexelOracle(im, s.layout);
        EXPECT_LT(relativeCoefficientError(p.radiance, q), 1e-6) << describe(s);
        // A white furnace: L00 = 2 x the solid angle covered / sqrt(4 pi)... = 2 sum(omega) Y00.
        EXPECT_NEAR(p.radiance.L[0].x, 2.0 * p.stats.solidAngleSum * shNormalization(0, 0), 1e-6)
            << describe(s);
    }
}

TEST(ProjectionTables, PoleRowsCubeSeamsAndDiscRims) {
    // Pole rows of the equirect.
    for (int w : {64, 130, 2048}) {
        const int h = w / 2;
        for (int x : {0, 1, w / 3, w - 1}) {
            expectSingleTexel(Layout::Equirect, w, h, x, 0, "north pole row");
            expectSingleTexel(Layout::Equirect, w, h, x, h - 1, "south pole row");
        }
    }
    // Cube face seams: the first and last rows and columns of every cell.
    for (const LayoutCase& s :
         {LayoutCase{Layout::Cross, 64, 48}, LayoutCase{Layout::Cross, 48, 64},
          LayoutCase{Layout::Strip, 96, 16}, LayoutCase{Layout::Strip, 17, 102}}) {
        const int F = s.layout == Layout::Strip ? std::min(s.width, s.height)
                                                : (s.width > s.height ? s.width / 4 : s.width / 3);
        for (int y = 0; y < s.height; y += F)
            for (int x = 0; x < s.width; x += F)
                for (int dx : {0, F - 1})
                    for (int dy : {0, F - 1})
                        expectSingleTexel(s.layout, s.width, s.height, x + dx, y + dy,
                                          describe(s) + " seam");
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

}  // namespace
