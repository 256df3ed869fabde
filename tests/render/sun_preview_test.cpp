// preview.png?sun=1 (shaders/preview.frag, render/probe_preview.h): the sphere is lit by the
// residual SH plus the extracted sun, E/pi = residual E/pi + irradiance max(n.d, 0)/pi.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <glm/geometric.hpp>

#include "probe/irradiance.h"
#include "probe/probe.h"
#include "probe/render/probe_preview.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

TEST(SunPreview, FloatReadbackIsResidualPlusTheSunToOneInTenThousand) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    PreviewRequest request;
    request.matrices = M;
    request.size = 96;
    request.exposureEv = -0.5;
    request.output = Output::LinearFloat;
    const glm::dvec3 d = glm::normalize(glm::dvec3(0.4, 0.7, 0.6));
    const glm::dvec3 irradiance(3.0, 2.5, 1.5);
    request.sun = PreviewRequest::SunLight{d, irradiance};
    const RenderResult lit = renderOk(request);
    ASSERT_TRUE(lit.ok());
    double worst = 0.0;
    int sunlit = 0;
    for (int row = 0; row < request.size; ++row)
        for (int column = 0; column < request.size; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, request.size);
            if (glm::dot(p, p) > 1.0 - 1e-3) continue;  // the rim: dz/dp blows float error up
            const glm::dvec3 n = sphereNormal(p);
            const double cosine = std::max(glm::dot(n, d), 0.0);
            sunlit += cosine > 0.5;
            const glm::dvec3 want = std::exp2(request.exposureEv) *
                                    (evaluateIrradiance(M, n) + irradiance * cosine) / std::numbers::pi;
            const float* px = floatPixel(lit, column, row);
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, std::abs(px[k] - want[k]) / want[k]);
        }
    EXPECT_LT(worst, 1e-4);
    EXPECT_GT(sunlit, 500);  // the sun lights a good part of the sphere
}

// makePreviewRequest of a sun=1 result takes the residual's matrices and the sun.
TEST(SunPreview, RequestOfASunResultUsesTheResidualAndTheLight) {
    Image image = probeImage(Layout::Equirect, 128, 64, [](glm::dvec3 d) {
        return glm::dvec3(1.0 + 0.3 * d.y) +
               (glm::dot(d, glm::normalize(glm::dvec3(0.5, 0.6, 0.3))) > 0.9995 ? glm::dvec3(4e4)
                                                                                : glm::dvec3(0.0));
    });
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.sun = true;
    const ProbeResult r = analyzeImage(image, o);
    ASSERT_TRUE(r.sun && r.sun->sun) << (r.sun ? r.sun->reason : "");
    const PreviewRequest request = makePreviewRequest(r, PreviewParams{}, nullptr, "");
    ASSERT_TRUE(request.sun.has_value());
    EXPECT_EQ(request.sun->direction, r.sun->sun->direction);
    EXPECT_EQ(request.sun->irradiance, r.sun->sun->irradiance);
    EXPECT_EQ(request.matrices.r, r.sun->residualMatrices.r);
    o.sun = false;
    EXPECT_FALSE(
        makePreviewRequest(analyzeImage(image, o), PreviewParams{}, nullptr, "").sun.has_value());
}

}  // namespace
}  // namespace probe::render
