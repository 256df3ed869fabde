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
#include <vector>

#include "probe/projection.h"
#include "reference.h"

namespace {

using probe::Image;
using probe::Layout;

// sum over texels of value x (texel integral), per channel: the coefficients the image defines.
std::vector<std::array<double, 3>> exactCoefficients(const Image& image, int order) {
    std::vector<std::array<double, 3>> L(std::size_t((order + 1) * (order + 1)), {0, 0, 0});
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const std::vector<double> Y =
                probe_test::referenceTexelBasis(Layout::Equirect, image.width, image.height, x, y, order);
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
