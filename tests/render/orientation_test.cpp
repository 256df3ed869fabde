// A probe with one bright spot, in three layouts and both frames, projected by the core
// (probe::analyzeImage): the preview's sphere is brightest where its normal faces the spot.
#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "probe/frame.h"
#include "probe/probe.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

struct LayoutCase {
    Layout layout;
    int width, height;
};

class Orientation : public ::testing::TestWithParam<LayoutCase> {};

// The normal of the brightest (red channel) sphere pixel of a float preview.
glm::dvec3 brightestNormal(const RenderResult& r) {
    float best = -1e30f;
    glm::dvec3 normal(0.0);
    for (int row = 0; row < r.height; ++row) {
        for (int column = 0; column < r.width; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, r.width);
            if (glm::dot(p, p) > 1.0) continue;
            const float value = floatPixel(r, column, row)[0];
            if (value > best) {
                best = value;
                normal = sphereNormal(p);
            }
        }
    }
    return normal;
}

RenderResult preview(const ProbeResult& probe, int size) {
    PreviewRequest request;
    request.matrices = probe.matrices;
    request.size = size;
    request.output = Output::LinearFloat;
    return sharedRenderer().renderNow(request);
}

TEST_P(Orientation, SphereLightsTowardTheSpotInBothFrames) {
    const LayoutCase c = GetParam();
    const glm::dvec3 spot = glm::normalize(glm::dvec3(0.5, 0.4, 0.75));  // paper frame
    const Image image = probeImage(c.layout, c.width, c.height, [&](glm::dvec3 d) { return spotRadiance(spot, d); });
    const int size = 64;
    RenderResult previews[2];
    int i = 0;
    for (Frame frame : {Frame::Paper, Frame::ThreeJs}) {
        ProbeOptions options;
        options.layout = c.layout;
        options.order = 2;
        options.frame = frame;
        const ProbeResult probe = analyzeImage(image, options);
        RenderResult& r = previews[i++];
        r = preview(probe, size);
        ASSERT_TRUE(r.ok()) << r.error;
        const glm::dvec3 expected = fromPaperFrame(spot, frame);
        const glm::dvec3 brightest = brightestNormal(r);
        // Order-2 irradiance of a narrow lobe peaks at the lobe's direction (a few pixels' slack).
        EXPECT_GT(glm::dot(brightest, expected), 0.97)
            << layoutName(c.layout) << " " << frameName(frame) << ": brightest normal (" << brightest.x
            << ", " << brightest.y << ", " << brightest.z << ")";
        // The side facing the spot is brighter than the side away from it.
        const int column = expected.x > 0 ? size * 3 / 4 : size / 4;
        const int mirrored = size - 1 - column;
        EXPECT_GT(floatPixel(r, column, size / 2)[0], 1.5f * floatPixel(r, mirrored, size / 2)[0]);
    }
    // paper = threejs with x negated: the two previews are mirror images of each other.
    double worst = 0.0;
    for (int row = 0; row < size; ++row) {
        for (int column = 0; column < size; ++column) {
            const float a = floatPixel(previews[0], column, row)[1];
            const float b = floatPixel(previews[1], size - 1 - column, row)[1];
            worst = std::max(worst, double(std::abs(a - b)) / (1e-3 + std::abs(a)));
        }
    }
    EXPECT_LT(worst, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Layouts, Orientation,
                         ::testing::Values(LayoutCase{Layout::Equirect, 256, 128},
                                           LayoutCase{Layout::Angular, 128, 128},
                                           LayoutCase{Layout::MirrorBall, 128, 128},
                                           LayoutCase{Layout::Cross, 128, 96},
                                           LayoutCase{Layout::Strip, 384, 64}),
                         [](const auto& testInfo) { return std::string(layoutName(testInfo.param.layout)); });

}  // namespace
}  // namespace probe::render
