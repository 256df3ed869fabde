// Sphere pixels against the CPU oracle probe::evaluateIrradiance, and the camera of the
// contract (centre normal (0,0,1), top-centre normal (0,1,0)).
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "probe/irradiance.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;



// Matrices with E(n) = (x, y, z): M[3][c] = M[c][3] = 1/2 for channel c's coordinate.
IrradianceMatrices normalMatrices() {
    IrradianceMatrices M;
    M.r[0][3] = M.r[3][0] = 0.5;
    M.g[1][3] = M.g[3][1] = 0.5;
    M.b[2][3] = M.b[3][2] = 0.5;
    return M;
}

TEST(Preview, EglIsAvailableOnThisMachine) {
    Renderer& renderer = sharedRenderer();
    ASSERT_TRUE(renderer.available()) << renderer.unavailableReason();
    EXPECT_EQ(renderer.unavailableReason(), "");
    EXPECT_NE(renderer.description().find("OpenGL ES 3"), std::string::npos) << renderer.description();
}

TEST(Preview, EverySpherePixelIsSrgbOfExposedIrradianceOverPi) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    const int size = 96;
    const double ev = 1.5;
    PreviewRequest request;
    request.matrices = M;
    request.size = size;
    request.exposureEv = ev;
    const RenderResult result = renderOk(request);
    ASSERT_TRUE(result.ok());
    const Rgba8 image = decodePng(result.png);
    ASSERT_EQ(image.width, size);
    ASSERT_EQ(image.height, size);
    int sphere = 0, worst = 0, clipped = 0;
    for (int row = 0; row < size; ++row) {
        for (int column = 0; column < size; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, size);
            const double r2 = glm::dot(p, p);
            if (std::abs(r2 - 1.0) < 1e-5) continue;  // float rounding may put it either side
            const std::uint8_t* px = image.at(column, row);
            if (r2 > 1.0) {
                EXPECT_EQ(px[3], 0) << column << "," << row;
                continue;
            }
            ++sphere;
            EXPECT_EQ(px[3], 255);
            const glm::dvec3 E = evaluateIrradiance(M, sphereNormal(p));
            const glm::dvec3 value = std::exp2(ev) * E / std::numbers::pi;
            for (int k = 0; k < 3; ++k) {
                if (value[k] > 1.0) ++clipped;
                const int expected = int(std::lround(255.0 * srgbEncode(value[k])));
                worst = std::max(worst, std::abs(int(px[k]) - expected));
            }
        }
    }
    EXPECT_GT(sphere, int(0.75 * size * size));
    EXPECT_LE(worst, 1) << "largest difference in 1/255 steps";
    EXPECT_GT(clipped, 0) << "the probe should reach the clamp somewhere, to test it";
}

TEST(Preview, FloatReadbackMatchesTheCpuToOneInTenThousand) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    const int size = 64;
    const double ev = 1.25;
    PreviewRequest request;
    request.matrices = M;
    request.size = size;
    request.exposureEv = ev;
    request.output = Output::LinearFloat;
    const RenderResult result = renderOk(request);
    ASSERT_TRUE(result.ok());
    ASSERT_EQ(result.rgba.size(), std::size_t(size * size * 4));
    double worst = 0.0;
    for (int row = 0; row < size; ++row) {
        for (int column = 0; column < size; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, size);
            if (glm::dot(p, p) > 1.0 - 1e-3) continue;  // at the rim dz/dp blows float error up
            const glm::dvec3 expected = std::exp2(ev) * evaluateIrradiance(M, sphereNormal(p)) / std::numbers::pi;
            const float* px = floatPixel(result, column, row);
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(px[k] - expected[k]) / expected[k]);
            EXPECT_EQ(px[3], 1.0f);
        }
    }
    EXPECT_LT(worst, 1e-4) << "largest relative difference";
}

// E(n) = n and 2^EV = pi make each pixel show the normal the shader used.
RenderResult renderNormals(int size) {
    PreviewRequest request;
    request.matrices = normalMatrices();
    request.size = size;
    request.exposureEv = std::log2(std::numbers::pi);
    request.output = Output::LinearFloat;
    return renderOk(request);
}

glm::dvec3 normalAt(const RenderResult& r, int column, int row) {
    const float* px = floatPixel(r, column, row);
    return {px[0], px[1], px[2]};
}

TEST(Preview, CameraOnPlusZWithPlusYUp) {
    const int size = 101;  // odd: a pixel sits at the exact centre
    const RenderResult r = renderNormals(size);
    ASSERT_TRUE(r.ok());
    const int mid = size / 2;
    const glm::dvec3 centre = normalAt(r, mid, mid);
    EXPECT_NEAR(centre.x, 0.0, 1e-5);
    EXPECT_NEAR(centre.y, 0.0, 1e-5);
    EXPECT_NEAR(centre.z, 1.0, 1e-5);
    // The top-centre pixel: the last pixel before the image edge, whose normal is (0,1,0).
    const glm::dvec3 top = normalAt(r, mid, 0);
    EXPECT_NEAR(top.x, 0.0, 1e-5);
    EXPECT_NEAR(top.y, 1.0 - 1.0 / size, 1e-5);
    EXPECT_GT(glm::dot(top, glm::dvec3(0, 1, 0)), 0.98);
    EXPECT_LT(normalAt(r, mid, size - 1).y, -0.98);  // bottom: -Y
    EXPECT_LT(normalAt(r, 0, mid).x, -0.98);         // left: -X
    EXPECT_GT(normalAt(r, size - 1, mid).x, 0.98);   // right: +X
    // Every sphere pixel: the contract's normal, unit length.
    for (int row = 0; row < size; ++row) {
        for (int column = 0; column < size; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, size);
            if (glm::dot(p, p) > 1.0 - 1e-3) continue;
            const glm::dvec3 n = normalAt(r, column, row);
            ASSERT_LT(glm::length(n - sphereNormal(p)), 1e-4) << column << "," << row;
        }
    }
}

TEST(Preview, ExposureDoublesPerStop) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    PreviewRequest request;
    request.matrices = M;
    request.size = 16;
    request.output = Output::LinearFloat;
    const RenderResult base = renderOk(request);
    request.exposureEv = 1.0;
    const RenderResult brighter = renderOk(request);
    ASSERT_TRUE(base.ok() && brighter.ok());
    const float* a = floatPixel(base, 8, 8);
    const float* b = floatPixel(brighter, 8, 8);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], 2.0f * a[k], 1e-5f * std::abs(a[k]));
}

// three.js ACESFilmicToneMapping (Hill's fit, 1/0.6 pre-scale), the oracle of `aces`.
double acesChannel(glm::dvec3 c, int k) {
    const glm::dmat3 input(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777);
    const glm::dmat3 output(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602);
    glm::dvec3 v = input * (glm::max(c, 0.0) / 0.6);  // the shader clamps SH ringing first
    glm::dvec3 a = v * (v + 0.0245786) - 0.000090537;
    glm::dvec3 b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return std::clamp((output * (a / b))[k], 0.0, 1.0);
}

TEST(Preview, AcesIsThreeJsFilmicThenSrgb) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    const int size = 48;
    PreviewRequest request;
    request.matrices = M;
    request.size = size;
    request.exposureEv = 1.0;
    request.tonemap = Tonemap::Aces;
    const RenderResult result = renderOk(request);
    ASSERT_TRUE(result.ok());
    const Rgba8 image = decodePng(result.png);
    int worst = 0;
    for (int row = 0; row < size; ++row) {
        for (int column = 0; column < size; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, size);
            if (glm::dot(p, p) > 1.0 - 1e-5) continue;
            const glm::dvec3 value = 2.0 * evaluateIrradiance(M, sphereNormal(p)) / std::numbers::pi;
            for (int k = 0; k < 3; ++k) {
                const int expected = int(std::lround(255.0 * srgbEncode(acesChannel(value, k))));
                worst = std::max(worst, std::abs(int(image.at(column, row)[k]) - expected));
            }
        }
    }
    EXPECT_LE(worst, 1);
}

TEST(Preview, NegativeIrradianceClampsToBlack) {
    IrradianceMatrices M;
    M.r[3][3] = M.g[3][3] = M.b[3][3] = -1.0;  // E(n) = -1 everywhere
    for (Tonemap tonemap : {Tonemap::None, Tonemap::Aces}) {
        PreviewRequest request;
        request.matrices = M;
        request.size = 8;
        request.tonemap = tonemap;
        const RenderResult result = renderOk(request);
        ASSERT_TRUE(result.ok());
        const Rgba8 image = decodePng(result.png);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(image.at(4, 4)[k], 0) << tonemapName(tonemap);
    }
}

}  // namespace
}  // namespace probe::render
