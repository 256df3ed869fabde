// Layouts (layout.h): names and shape checks, the exact solid angle of every texel of every
// layout at many sizes (odd and tiny ones included), texel directions against the conventions
// written again independently (support/reference.cpp), direction <-> pixel round trips, the
// continuity of cube-face seams, and the vertical cross's rotated -Z cell.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "probe/error.h"
#include "probe/layout.h"
#include "layout_cases.h"
#include "reference.h"

namespace {

using probe::Layout;
using probe_test::dvec3;
using probe_test::describe;
using probe_test::kFourPi;
using probe_test::LayoutCase;
using probe_test::kPi;

bool isDisc(Layout layout) { return layout == Layout::Angular || layout == Layout::MirrorBall; }

// Every layout at tiny, odd and modest sizes.
std::vector<LayoutCase> allShapes() {
    return probe_test::layoutCases({1, 2, 3, 7, 64}, {1, 2, 3, 5, 7, 64, 101}, {1, 2, 3, 5, 16});
}

// Smaller sizes for the per-texel comparison against the (slower) reference quadrature.
std::vector<LayoutCase> texelShapes() {
    return probe_test::layoutCases({1, 3, 8, 31}, {1, 2, 3, 8, 15, 32}, {1, 3, 8});
}

// ---- Names and shapes ----

TEST(LayoutNames, RoundTrip) {
    const std::vector<std::pair<Layout, std::string>> names = {
        {Layout::Equirect, "equirect"}, {Layout::Angular, "angular"},
        {Layout::MirrorBall, "mirrorball"}, {Layout::Cross, "cross"},
        {Layout::Strip, "strip"},       {Layout::Faces, "faces"}};
    for (const auto& [layout, name] : names) {
        EXPECT_EQ(probe::layoutName(layout), name);
        EXPECT_EQ(probe::parseLayout(name), layout);
    }
    EXPECT_EQ(probe::parseLayout("lat-long"), std::nullopt);
    EXPECT_EQ(probe::parseLayout("Equirect "), std::nullopt);
}

TEST(ChooseLayout, AutoFollowsTheAspectRatio) {
    const struct {
        int w, h;
        Layout expected;
    } cases[] = {{512, 256, Layout::Equirect}, {2, 1, Layout::Equirect}, {250, 250, Layout::Angular},
                 {1, 1, Layout::Angular},      {400, 300, Layout::Cross}, {300, 400, Layout::Cross},
                 {1536, 256, Layout::Strip},   {256, 1536, Layout::Strip}};
    for (const auto& c : cases) {
        const probe::LayoutChoice choice = probe::chooseLayout(std::nullopt, c.w, c.h);
        EXPECT_EQ(choice.layout, c.expected) << c.w << "x" << c.h;
        EXPECT_TRUE(choice.guessed);
    }
}

void expectWrongShape(std::optional<Layout> requested, int w, int h) {
    try {
        probe::chooseLayout(requested, w, h);
        ADD_FAILURE() << w << "x" << h << " accepted";
    } catch (const probe::Error& e) {
        EXPECT_EQ(e.kind(), probe::ErrorKind::Unusable) << w << "x" << h;
        EXPECT_EQ(e.code(), "wrong_shape") << w << "x" << h;
    }
}

TEST(ChooseLayout, RejectsShapesThatFitNoLayout) {
    expectWrongShape(std::nullopt, 500, 300);
    expectWrongShape(std::nullopt, 257, 128);
    expectWrongShape(std::nullopt, 0, 0);
    expectWrongShape(Layout::Equirect, 64, 64);  // a 1:1 image forced to equirect
    expectWrongShape(Layout::Angular, 64, 32);
    expectWrongShape(Layout::MirrorBall, 65, 64);
    expectWrongShape(Layout::Cross, 401, 300);
    expectWrongShape(Layout::Cross, 512, 256);
    expectWrongShape(Layout::Strip, 100, 17);
}

TEST(ChooseLayout, KeepsARequestedLayoutThatFits) {
    const probe::LayoutChoice mirror = probe::chooseLayout(Layout::MirrorBall, 64, 64);
    EXPECT_EQ(mirror.layout, Layout::MirrorBall);
    EXPECT_FALSE(mirror.guessed);
    EXPECT_EQ(probe::chooseLayout(Layout::Strip, 6, 1).layout, Layout::Strip);
    EXPECT_EQ(probe::chooseLayout(Layout::Cross, 9, 12).layout, Layout::Cross);
}

// ---- Solid angles ----

TEST(TexelSolidAngle, EveryLayoutAndSizeSumsToFourPi) {
    for (const LayoutCase& c : allShapes()) {
        double sum = 0.0;
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) {
                const probe::TexelGeometry g = probe::texelGeometry(c.layout, c.width, c.height, x, y);
                ASSERT_GE(g.solidAngle, 0.0) << describe(c) << " texel " << x << "," << y;
                if (g.solidAngle > 0.0) {
                    ASSERT_NEAR(glm::length(g.direction), 1.0, 1e-12) << describe(c);
                }
                sum += g.solidAngle;
            }
        EXPECT_NEAR(sum / kFourPi, 1.0, 1e-9) << describe(c) << ": sum " << sum;
    }
}

TEST(TexelSolidAngle, EveryTexelEqualsTheIndependentIntegral) {
    for (const LayoutCase& c : texelShapes()) {
        double worst = 0.0;
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) {
                const double expected = probe_test::referenceTexelSolidAngle(c.layout, c.width, c.height, x, y);
                const double got = probe::texelGeometry(c.layout, c.width, c.height, x, y).solidAngle;
                worst = std::max(worst, std::abs(got - expected) / (expected + 1e-6));
                EXPECT_NEAR(got, expected, 1e-12 + 1e-9 * expected)
                    << describe(c) << " texel " << x << "," << y;
            }
        RecordProperty(describe(c), std::to_string(worst));
    }
}

TEST(TexelSolidAngle, EmptyTexelsHaveNone) {
    // Texels of the disc layouts wholly outside the disc, and the cross's empty cells.
    for (Layout layout : {Layout::Angular, Layout::MirrorBall}) {
        EXPECT_EQ(probe::texelGeometry(layout, 16, 16, 0, 0).solidAngle, 0.0);
        EXPECT_EQ(probe::texelGeometry(layout, 16, 16, 15, 15).solidAngle, 0.0);
        EXPECT_EQ(probe::texelGeometry(layout, 16, 16, 15, 0).solidAngle, 0.0);
    }
    const int f = 4;
    for (int y = 0; y < f; ++y)
        for (int x = 0; x < f; ++x) {
            EXPECT_EQ(probe::texelGeometry(Layout::Cross, 4 * f, 3 * f, x, y).solidAngle, 0.0);
            EXPECT_EQ(probe::texelGeometry(Layout::Cross, 4 * f, 3 * f, 3 * f + x, 2 * f + y).solidAngle, 0.0);
            EXPECT_EQ(probe::texelGeometry(Layout::Cross, 3 * f, 4 * f, 2 * f + x, 3 * f + y).solidAngle, 0.0);
            EXPECT_EQ(probe::texelGeometry(Layout::Cross, 3 * f, 4 * f, x, 2 * f + y).solidAngle, 0.0);
        }
}

// A(s, t) of layout.h, checked against direct integration of dOmega = ds dt / (1+s^2+t^2)^1.5.
TEST(CubeSolidAngle, EqualsTheIntegralOfTheJacobian) {
    EXPECT_NEAR(probe::cubeSolidAngle(-1, -1, 1, 1), kFourPi / 6.0, 1e-14);
    const double rects[][4] = {{-1, -1, -0.5, -0.75}, {0.1, 0.2, 0.3, 0.9}, {-0.25, -0.3, 0.25, 0.1},
                               {0.9, 0.9, 1.0, 1.0},  {-1, 0.5, 1, 0.6}};
    for (const auto& r : rects)
        EXPECT_NEAR(probe::cubeSolidAngle(r[0], r[1], r[2], r[3]),
                    probe_test::cubeSolidAngleByQuadrature(r[0], r[1], r[2], r[3]), 1e-14);
}

TEST(CubeFaceDirection, FollowsTheOpenGLFaceTable) {
    const double samples[][2] = {{0, 0}, {0.5, -0.25}, {-1, 1}, {1, 1}, {-0.3, 0.8}};
    for (int face = 0; face < 6; ++face)
        for (const auto& st : samples) {
            const dvec3 got = probe::cubeFaceDirection(probe::kCubeFaces[std::size_t(face)], st[0], st[1]);
            const dvec3 expected = probe_test::referenceCubeDirection(face, st[0], st[1]);
            EXPECT_LT(probe_test::angleBetween(got, expected), 1e-14) << "face " << face;
        }
}

double areaG(double r) { return 0.5 * r * r; }              // f = 1: plain area
double angularG(double r) { return 1.0 - std::cos(kPi * r); }  // f = pi sin(pi r)/r
double mirrorBallG(double r) { return 2.0 * r * r; }        // f = 4
double unitF(double) { return 1.0; }

TEST(TexelSolidAngleDisc, IntegratesOverTheSquareClippedToTheDisc) {
    EXPECT_NEAR(probe::texelSolidAngleDisc(-1, -1, 1, 1, areaG), kPi, 1e-13);
    EXPECT_NEAR(probe::texelSolidAngleDisc(0, 0, 1, 1, areaG), kPi / 4.0, 1e-13);
    EXPECT_NEAR(probe::texelSolidAngleDisc(-0.5, -0.5, 0.5, 0.5, areaG), 1.0, 1e-13);
    EXPECT_NEAR(probe::texelSolidAngleDisc(-2, -2, 2, 2, angularG), kFourPi, 1e-12);
    EXPECT_NEAR(probe::texelSolidAngleDisc(-1, -1, 1, 1, mirrorBallG), kFourPi, 1e-12);
    EXPECT_EQ(probe::texelSolidAngleDisc(0.8, 0.8, 1.0, 1.0, areaG), 0.0);  // outside the disc
    const double squares[][4] = {{0.5, 0.5, 1, 1}, {0.9, -0.1, 1.0, 0.1}, {-0.7, 0.6, -0.6, 0.8},
                                 {0.2, 0.3, 0.25, 0.35}, {-1, -0.05, -0.95, 0.05}};
    for (const auto& q : squares) {
        EXPECT_NEAR(probe::texelSolidAngleDisc(q[0], q[1], q[2], q[3], areaG),
                    probe_test::discSolidAngleByQuadrature(q[0], q[1], q[2], q[3], unitF), 1e-13);
        EXPECT_NEAR(probe::texelSolidAngleDisc(q[0], q[1], q[2], q[3], angularG),
                    probe_test::discSolidAngleByQuadrature(q[0], q[1], q[2], q[3],
                                                           probe_test::angularJacobian),
                    1e-12);
    }
}

// ---- Directions ----

// The largest angle from -Z among the directions that the part of texel (x, y) inside the disc
// sees: that of its point nearest to the disc's centre.
double farthestAngleFromMinusZ(Layout layout, int n, int x, int y) {
    const double half = 0.5 * n;
    const double u0 = (x - half) / half, u1 = (x + 1 - half) / half;
    const double v1 = (half - y) / half, v0 = (half - y - 1) / half;
    const double u = std::clamp(0.0, u0, u1), v = std::clamp(0.0, v0, v1);
    const double r = std::min(1.0, std::sqrt(u * u + v * v));
    return layout == Layout::Angular ? kPi * (1.0 - r) : kPi - 2.0 * std::asin(r);
}

TEST(TexelGeometry, DirectionsFollowTheWrittenConventions) {
    for (const LayoutCase& c : texelShapes())
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) {
                const probe::TexelGeometry g = probe::texelGeometry(c.layout, c.width, c.height, x, y);
                const auto expected = probe_test::referenceTexelDirection(c.layout, c.width, c.height, x, y);
                if (expected) {
                    EXPECT_LT(probe_test::angleBetween(g.direction, *expected), 1e-12)
                        << describe(c) << " texel " << x << "," << y;
                } else if (g.solidAngle > 0.0) {
                    // A disc rim texel whose centre lies outside the disc: its direction must
                    // be one the texel's part inside the disc sees.
                    ASSERT_TRUE(isDisc(c.layout)) << describe(c) << " texel " << x << "," << y;
                    EXPECT_LE(probe_test::angleBetween(g.direction, {0, 0, -1}),
                              farthestAngleFromMinusZ(c.layout, c.width, x, y) + 1e-9)
                        << describe(c) << " texel " << x << "," << y;
                }
            }
}

TEST(TexelGeometry, LandmarksOfEachLayout) {
    // Equirect: the image centre is three.js +X = paper -X; the top row is +Y.
    EXPECT_LT(probe_test::angleBetween(probe::texelGeometry(Layout::Equirect, 64, 32, 32, 16).direction,
                                       {-1, 0, 0}), 0.1);
    const probe::TexelGeometry top = probe::texelGeometry(Layout::Equirect, 64, 32, 10, 0);
    EXPECT_GT(top.direction.y, 0.99);
    // Angular and mirror ball: the centre texel of an odd image is +Z, up is +Y, right is +X.
    for (Layout layout : {Layout::Angular, Layout::MirrorBall}) {
        EXPECT_LT(probe_test::angleBetween(probe::texelGeometry(layout, 9, 9, 4, 4).direction, {0, 0, 1}), 1e-12);
        EXPECT_GT(probe::texelGeometry(layout, 9, 9, 4, 2).direction.y, 0.1);
        EXPECT_GT(probe::texelGeometry(layout, 9, 9, 6, 4).direction.x, 0.1);
    }
    // The 1x1 angular map: one texel, +Z, the whole sphere.
    const probe::TexelGeometry one = probe::texelGeometry(Layout::Angular, 1, 1, 0, 0);
    EXPECT_NEAR(one.solidAngle, kFourPi, 1e-12);
    EXPECT_LT(probe_test::angleBetween(one.direction, {0, 0, 1}), 1e-12);
}

// The equirect 2x1 corner case: texel 1 centre is phi = pi/2, theta = pi/2, three.js +Z.
TEST(TexelGeometry, TinyEquirect) {
    const probe::TexelGeometry a = probe::texelGeometry(Layout::Equirect, 2, 1, 0, 0);
    const probe::TexelGeometry b = probe::texelGeometry(Layout::Equirect, 2, 1, 1, 0);
    EXPECT_NEAR(a.solidAngle, 2.0 * kPi, 1e-12);
    EXPECT_NEAR(b.solidAngle, 2.0 * kPi, 1e-12);
    EXPECT_LT(probe_test::angleBetween(a.direction, {0, 0, -1}), 1e-12);
    EXPECT_LT(probe_test::angleBetween(b.direction, {0, 0, 1}), 1e-12);
}

// ---- Direction <-> pixel ----

TEST(DirectionToPixel, InvertsTexelCentres) {
    for (const LayoutCase& c : texelShapes())
        for (int y = 0; y < c.height; ++y)
            for (int x = 0; x < c.width; ++x) {
                const auto d = probe_test::referenceTexelDirection(c.layout, c.width, c.height, x, y);
                if (!d) continue;
                for (double scale : {1.0, 3.7}) {
                    const glm::dvec2 p = probe::directionToPixel(c.layout, c.width, c.height, *d * scale);
                    EXPECT_NEAR(p.x, x + 0.5, 1e-7) << describe(c) << " texel " << x << "," << y;
                    EXPECT_NEAR(p.y, y + 0.5, 1e-7) << describe(c) << " texel " << x << "," << y;
                }
            }
}

// Largest angle between the texel's centre direction and its corners' (the texel's radius).
double texelRadius(const LayoutCase& c, int x, int y, dvec3 centre) {
    double radius = 0.0;
    const double eps = 1e-9;
    for (double cx : {x + eps, x + 1 - eps})
        for (double cy : {y + eps, y + 1 - eps}) {
            const auto s = probe_test::referenceSample(c.layout, c.width, c.height, cx, cy);
            if (s) radius = std::max(radius, probe_test::angleBetween(s->direction, centre));
        }
    return radius;
}

TEST(DirectionToPixel, LandsInTheTexelThatSeesTheDirection) {
    const std::vector<LayoutCase> cases = {
        {Layout::Equirect, 64, 32}, {Layout::Angular, 33, 33}, {Layout::MirrorBall, 33, 33},
        {Layout::Cross, 32, 24},    {Layout::Cross, 24, 32},   {Layout::Strip, 48, 8},
        {Layout::Strip, 8, 48},     {Layout::Faces, 30, 5}};
    for (const LayoutCase& c : cases)
        for (const dvec3& d : probe_test::randomDirections(400, 11)) {
            if (isDisc(c.layout) && probe_test::angleBetween(d, {0, 0, -1}) < 0.3) continue;  // rim
            const glm::dvec2 p = probe::directionToPixel(c.layout, c.width, c.height, d);
            ASSERT_TRUE(p.x >= 0.0 && p.x <= c.width && p.y >= 0.0 && p.y <= c.height)
                << describe(c) << " pixel " << p.x << "," << p.y;
            const int x = std::min(int(p.x), c.width - 1), y = std::min(int(p.y), c.height - 1);
            const probe::TexelGeometry g = probe::texelGeometry(c.layout, c.width, c.height, x, y);
            ASSERT_GT(g.solidAngle, 0.0) << describe(c) << " texel " << x << "," << y;
            EXPECT_LE(probe_test::angleBetween(d, g.direction), 1.05 * texelRadius(c, x, y, g.direction) + 1e-9)
                << describe(c) << " texel " << x << "," << y;
        }
}

// The six axes, the cube's corners and the poles: the directions where conventions meet.
TEST(DirectionToPixel, AxesAndCornersLandInTheirTexels) {
    std::vector<dvec3> directions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (double x : {-1.0, 1.0})
        for (double y : {-1.0, 1.0})
            for (double z : {-1.0, 1.0}) directions.push_back(glm::normalize(dvec3(x, y, z)));
    const std::vector<LayoutCase> cases = {
        {Layout::Equirect, 64, 32}, {Layout::Angular, 32, 32}, {Layout::MirrorBall, 33, 33},
        {Layout::Cross, 32, 24},    {Layout::Cross, 24, 32},   {Layout::Strip, 48, 8},
        {Layout::Strip, 8, 48},     {Layout::Faces, 30, 5}};
    for (const LayoutCase& c : cases)
        for (const dvec3& d : directions) {
            const glm::dvec2 p = probe::directionToPixel(c.layout, c.width, c.height, d);
            ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y)) << describe(c);
            ASSERT_TRUE(p.x >= 0.0 && p.x <= c.width && p.y >= 0.0 && p.y <= c.height)
                << describe(c) << " direction " << d.x << "," << d.y << "," << d.z << " -> " << p.x << "," << p.y;
            if (isDisc(c.layout) && d.z < -0.999) {
                // -Z is the whole rim.
                EXPECT_NEAR(std::hypot(p.x - 0.5 * c.width, p.y - 0.5 * c.height), 0.5 * c.width, 1e-6)
                    << describe(c) << ": -Z -> " << p.x << "," << p.y;
                continue;
            }
            // These directions fall on texel corners: one of the texels touching p must see d.
            bool seen = false;
            for (double dx : {-1e-9, 1e-9})
                for (double dy : {-1e-9, 1e-9}) {
                    const int x = std::clamp(int(std::floor(p.x + dx)), 0, c.width - 1);
                    const int y = std::clamp(int(std::floor(p.y + dy)), 0, c.height - 1);
                    const probe::TexelGeometry g = probe::texelGeometry(c.layout, c.width, c.height, x, y);
                    seen = seen || (g.solidAngle > 0.0 &&
                                    probe_test::angleBetween(d, g.direction) <= 1.05 * texelRadius(c, x, y, g.direction) + 1e-9);
                }
            EXPECT_TRUE(seen) << describe(c) << " direction " << d.x << "," << d.y << "," << d.z << " -> "
                              << p.x << "," << p.y;
        }
}

// ---- Cube seams ----

// In the crosses every pair of image-adjacent texels of two cells is adjacent on the cube too
// (that is what a cross is for): their directions differ by about one texel, never by more
// than a texel's diagonal, (2/F) sqrt(2) / (1 + ...) < 2 sqrt(2) / F.
void expectContinuousAcrossImageNeighbours(const LayoutCase& c, int f) {
    const double bound = 2.0 * std::sqrt(2.0) / f;
    int pairs = 0;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const probe::TexelGeometry g = probe::texelGeometry(c.layout, c.width, c.height, x, y);
            if (g.solidAngle == 0.0) continue;
            for (auto [nx, ny] : {std::pair{x + 1, y}, std::pair{x, y + 1}}) {
                if (nx >= c.width || ny >= c.height) continue;
                const probe::TexelGeometry n = probe::texelGeometry(c.layout, c.width, c.height, nx, ny);
                if (n.solidAngle == 0.0) continue;
                ++pairs;
                EXPECT_LT(probe_test::angleBetween(g.direction, n.direction), bound)
                    << describe(c) << " between " << x << "," << y << " and " << nx << "," << ny;
            }
        }
    EXPECT_GT(pairs, 0);
}

TEST(CubeSeams, CrossNeighboursAreCubeNeighbours) {
    for (int f : {5, 8}) {
        expectContinuousAcrossImageNeighbours({Layout::Cross, 4 * f, 3 * f}, f);
        expectContinuousAcrossImageNeighbours({Layout::Cross, 3 * f, 4 * f}, f);
    }
}

// Across each of the 12 cube edges: step one texel beyond a face's border texel, find the
// texel that sees that direction, and check it is the border texel's neighbour on the sphere.
void expectContinuousAcrossCubeEdges(const LayoutCase& c) {
    for (const probe_test::FaceCell& cell : probe_test::faceCells(c.layout, c.width, c.height)) {
        const int f = cell.size;
        const double step = 2.0 / f, bound = 1.6 * step;
        for (int i = 0; i < f; ++i) {
            const double along = -1.0 + (i + 0.5) * step;
            const double edge = 1.0 - 0.5 * step, beyond = 1.0 + 0.5 * step;
            const std::pair<double, double> inside[4] = {{edge, along}, {-edge, along}, {along, edge}, {along, -edge}};
            const std::pair<double, double> outside[4] = {{beyond, along}, {-beyond, along}, {along, beyond}, {along, -beyond}};
            for (int e = 0; e < 4; ++e) {
                const dvec3 from = glm::normalize(probe_test::referenceCubeDirection(cell.face, inside[e].first, inside[e].second));
                const dvec3 to = glm::normalize(probe_test::referenceCubeDirection(cell.face, outside[e].first, outside[e].second));
                const glm::dvec2 p = probe::directionToPixel(c.layout, c.width, c.height, to);
                const int x = std::clamp(int(p.x), 0, c.width - 1), y = std::clamp(int(p.y), 0, c.height - 1);
                const probe::TexelGeometry g = probe::texelGeometry(c.layout, c.width, c.height, x, y);
                ASSERT_GT(g.solidAngle, 0.0) << describe(c);
                EXPECT_LT(probe_test::angleBetween(g.direction, from), bound)
                    << describe(c) << " face " << cell.face << " edge " << e << " texel " << i;
            }
        }
    }
}

TEST(CubeSeams, EveryCubeEdgeIsContinuousInEveryCubeLayout) {
    for (int f : {5, 8}) {
        expectContinuousAcrossCubeEdges({Layout::Cross, 4 * f, 3 * f});
        expectContinuousAcrossCubeEdges({Layout::Cross, 3 * f, 4 * f});
        expectContinuousAcrossCubeEdges({Layout::Strip, 6 * f, f});
        expectContinuousAcrossCubeEdges({Layout::Strip, f, 6 * f});
        expectContinuousAcrossCubeEdges({Layout::Faces, 6 * f, f});
    }
}

// The vertical cross's -Z cell (column 1, row 3) is rotated by 180 degrees: its cell pixel
// (s', t') sees (s', t', -1), so its top edge joins -Y's bottom edge.
TEST(CubeSeams, VerticalCrossMinusZIsRotatedToJoinMinusY) {
    const int f = 8, w = 3 * f, h = 4 * f;
    const double s = -1.0 + 1.0 / f;  // the first texel's centre
    const probe::TexelGeometry topLeft = probe::texelGeometry(Layout::Cross, w, h, f, 3 * f);
    EXPECT_LT(probe_test::angleBetween(topLeft.direction, dvec3(s, s, -1.0)), 1e-12);
    const probe::TexelGeometry bottomRight = probe::texelGeometry(Layout::Cross, w, h, 2 * f - 1, 4 * f - 1);
    EXPECT_LT(probe_test::angleBetween(bottomRight.direction, dvec3(-s, -s, -1.0)), 1e-12);
    // -Y's bottom row (t -> 1) sees (s, -1, -1): the texel right above -Z's top row.
    for (int x = f; x < 2 * f; ++x) {
        const dvec3 above = probe::texelGeometry(Layout::Cross, w, h, x, 3 * f - 1).direction;
        const dvec3 below = probe::texelGeometry(Layout::Cross, w, h, x, 3 * f).direction;
        EXPECT_LT(probe_test::angleBetween(above, below), 2.0 / f) << "column " << x;
        EXPECT_LT(above.z, 0.0);
        EXPECT_LT(below.y, 0.0);
    }
    // And the horizontal cross's -Z is not rotated: its cell pixel (s, t) sees (-s, -t, -1).
    const probe::TexelGeometry horizontal = probe::texelGeometry(Layout::Cross, 4 * f, 3 * f, 3 * f, f);
    EXPECT_LT(probe_test::angleBetween(horizontal.direction, dvec3(-s, -s, -1.0)), 1e-12);
}

}  // namespace
