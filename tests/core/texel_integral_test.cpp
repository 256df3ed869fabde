// The equirect projection is exact for the image as pixels: each texel is the mean radiance
// over it, so the coefficient it defines is sum over texels of value x (the integral of Y_lm
// over the texel), not the basis at the texel's centre times its solid angle (a midpoint rule
// that fails where the mapping bends fast inside a texel: at the poles, and at small sizes).
// The reference integrates every texel again (referenceTexelBasis: the test support's own
// geometry and basis, Gauss-Legendre in the image's x and y, in double).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "probe/layout.h"
#include "probe/projection.h"
#include "reference.h"

namespace {

using probe::Image;
using probe::Layout;

// sum over texels of value x (texel integral), per channel: the coefficients the image defines.
std::vector<std::array<double, 3>> exactCoefficients(const Image& image, int order,
                                                     Layout layout = Layout::Equirect) {
    std::vector<std::array<double, 3>> L(std::size_t((order + 1) * (order + 1)), {0, 0, 0});
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const std::vector<double> Y =
                probe_test::referenceTexelBasis(layout, image.width, image.height, x, y, order);
            if (Y.empty()) continue;
            const float* p = &image.rgb[(std::size_t(y) * image.width + x) * 3];
            for (std::size_t k = 0; k < L.size(); ++k)
                for (int c = 0; c < 3; ++c) L[k][c] += double(p[c]) * Y[k];
        }
    return L;
}

// The largest |ours - exact| over coefficients and channels, relative to the largest |exact|.
double relativeError(const probe::Projection& ours, const std::vector<std::array<double, 3>>& exact) {
    double worst = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < exact.size(); ++k)
        for (int c = 0; c < 3; ++c) {
            scale = std::max(scale, std::abs(exact[k][c]));
            worst = std::max(worst, std::abs(ours.radiance.L[k][c] - exact[k][c]));
        }
    return worst / scale;
}

probe::ProjectOptions options(int order, probe::SumPrecision precision) {
    probe::ProjectOptions o;
    o.order = order;
    o.precision = precision;
    return o;
}

}  // namespace

// Random images at every power-of-two width from 2 to 256: the float kernels within 1e-7 of the
// largest coefficient, the double lanes within 1e-12; orders 2 and 4 (the error model's).
TEST(TexelIntegral, RandomEquirectsOfEverySizeAreExactForThePixels) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    for (int w = 2; w <= 256; w *= 2) {
        Image image(w, w / 2);
        for (float& v : image.rgb) v = value(rng);
        for (int order : {2, 4}) {
            const auto exact = exactCoefficients(image, order);
            const double f = relativeError(project(image, Layout::Equirect, options(order, probe::SumPrecision::Float)), exact);
            const double d = relativeError(project(image, Layout::Equirect, options(order, probe::SumPrecision::Double)), exact);
            EXPECT_LT(f, 1e-7) << w << "x" << w / 2 << " order " << order;
            EXPECT_LT(d, 1e-12) << w << "x" << w / 2 << " order " << order;
        }
    }
}

// One 1e9 texel on the top row (the pole) over a unit sky, 1024 x 512 and small sizes: the case
// where the centre's basis was 2e-3 of the largest coefficient off. The unit sky integrates to
// 2 sqrt(pi) in L00 and 0 elsewhere, so the reference is that plus (1e9 - 1) times the texel's
// integral.
TEST(TexelIntegral, ABrightTexelAtThePoleIsExact) {
    for (int w : {8, 64, 1024}) {
        const int h = w / 2, x = w / 3;
        Image image(w, h);
        std::fill(image.rgb.begin(), image.rgb.end(), 1.0f);
        for (int c = 0; c < 3; ++c) image.rgb[std::size_t(x) * 3 + c] = 1e9f;
        std::vector<std::array<double, 3>> exact(9, {0, 0, 0});
        const std::vector<double> Y = probe_test::referenceTexelBasis(Layout::Equirect, w, h, x, 0, 2);
        for (std::size_t k = 0; k < 9; ++k)
            for (int c = 0; c < 3; ++c)
                exact[k][c] = (k == 0 ? 2 * std::sqrt(M_PI) : 0.0) + (double(1e9f) - 1.0) * Y[k];
        const double f = relativeError(project(image, Layout::Equirect, options(2, probe::SumPrecision::Float)), exact);
        const double d = relativeError(project(image, Layout::Equirect, options(2, probe::SumPrecision::Double)), exact);
        EXPECT_LT(f, 1e-7) << w << "x" << h;
        EXPECT_LT(d, 1e-12) << w << "x" << h;
        std::printf("%dx%d pole texel: float %.1e, double %.1e of the largest coefficient\n", w, h, f, d);
    }
}

// The per-texel oracle (GeometrySource::PerTexel) integrates each equirect texel too, by its
// own quadrature: it and the tables agree to rounding.
TEST(TexelIntegral, ThePerTexelOracleIntegratesTexelsToo) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> value(0.0f, 2.0f);
    Image image(16, 8);
    for (float& v : image.rgb) v = value(rng);
    probe::ProjectOptions oracle = options(4, probe::SumPrecision::Double);
    oracle.geometry = probe::GeometrySource::PerTexel;
    const auto exact = exactCoefficients(image, 4);
    EXPECT_LT(relativeError(project(image, Layout::Equirect, oracle), exact), 1e-13);
}

// Random images of the discs and the cube layouts at every power-of-two size: the float
// kernels within 1e-7 of the largest coefficient, the double lanes within 1e-12, against the
// reference's own integration of every texel (clipped to the circle for the discs).
TEST(TexelIntegral, RandomDiscsAndCubesOfEverySizeAreExactForThePixels) {
    struct Shape {
        Layout layout;
        int w, h;
    };
    std::vector<Shape> shapes;
    for (int n = 2; n <= 32; n *= 2) {
        shapes.push_back({Layout::Angular, n, n});
        shapes.push_back({Layout::MirrorBall, n, n});
        shapes.push_back({Layout::Strip, 6 * n, n});
    }
    for (int n : {3, 5, 9}) {
        shapes.push_back({Layout::Angular, n, n});
        shapes.push_back({Layout::MirrorBall, n, n});
        shapes.push_back({Layout::Cross, 4 * n, 3 * n});
        shapes.push_back({Layout::Cross, 3 * n, 4 * n});
    }
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    for (const Shape& shape : shapes) {
        Image image(shape.w, shape.h);
        for (float& v : image.rgb) v = value(rng);
        for (int order : {2, 4}) {
            if (order == 4 && shape.h > 8) continue;  // the reference is slow
            const auto exact = exactCoefficients(image, order, shape.layout);
            const double f = relativeError(project(image, shape.layout, options(order, probe::SumPrecision::Float)), exact);
            const double d = relativeError(project(image, shape.layout, options(order, probe::SumPrecision::Double)), exact);
            EXPECT_LT(f, 1e-7) << probe::layoutName(shape.layout) << " " << shape.w << "x" << shape.h << " order " << order;
            EXPECT_LT(d, 1e-12) << probe::layoutName(shape.layout) << " " << shape.w << "x" << shape.h << " order " << order;
            if (order == 2)
                std::printf("%-10s %4dx%-4d float %.1e, double %.1e\n", std::string(probe::layoutName(shape.layout)).c_str(),
                            shape.w, shape.h, f, d);
        }
    }
}

// One 1e9 texel over a unit sky where the centre's basis was furthest off: just inside the rim
// of a 256 x 256 angular map and mirror ball (2.4e-3 of the largest coefficient before), and the
// corner texel of 8 x 8 and 16 x 16 cube faces (4.2e-3 and 5.1e-4). The unit sky integrates to
// 2 sqrt(pi) in L00 and 0 elsewhere (every layout covers the sphere once), so the reference is
// that plus (1e9 - 1) times the texel's integral.
TEST(TexelIntegral, ABrightTexelAtTheRimOrACubeCornerIsExact) {
    struct Case {
        Layout layout;
        int w, h, x, y;
    };
    // (217, 37): its far corner at r = 0.99991 of the disc, inside; (128, 0): cut by the rim.
    const Case cases[] = {{Layout::Angular, 256, 256, 217, 37}, {Layout::MirrorBall, 256, 256, 217, 37},
                          {Layout::Angular, 256, 256, 128, 0},  {Layout::MirrorBall, 256, 256, 128, 0},
                          {Layout::Strip, 48, 8, 8 * 4, 0},     {Layout::Strip, 96, 16, 16 * 2 + 15, 15}};
    for (const Case& c : cases) {
        Image image(c.w, c.h);
        std::fill(image.rgb.begin(), image.rgb.end(), 1.0f);
        for (int ch = 0; ch < 3; ++ch) image.rgb[(std::size_t(c.y) * c.w + c.x) * 3 + ch] = 1e9f;
        const std::vector<double> Y = probe_test::referenceTexelBasis(c.layout, c.w, c.h, c.x, c.y, 2);
        ASSERT_FALSE(Y.empty());
        std::vector<std::array<double, 3>> exact(9, {0, 0, 0});
        for (std::size_t k = 0; k < 9; ++k)
            for (int ch = 0; ch < 3; ++ch)
                exact[k][ch] = (k == 0 ? 2 * std::sqrt(M_PI) : 0.0) + (double(1e9f) - 1.0) * Y[k];
        const double f = relativeError(project(image, c.layout, options(2, probe::SumPrecision::Float)), exact);
        const double d = relativeError(project(image, c.layout, options(2, probe::SumPrecision::Double)), exact);
        EXPECT_LT(f, 1e-7) << probe::layoutName(c.layout) << " texel " << c.x << "," << c.y;
        EXPECT_LT(d, 1e-12) << probe::layoutName(c.layout) << " texel " << c.x << "," << c.y;
        std::printf("%-10s %dx%d texel (%d, %d): float %.1e, double %.1e of the largest coefficient\n",
                    std::string(probe::layoutName(c.layout)).c_str(), c.w, c.h, c.x, c.y, f, d);
    }
}
