// background=1: a pixel outside the sphere shows the probe's radiance in the direction
// normalize(x, y, -1) of the requested frame (shaders/README.md).
#include <cmath>
#include <memory>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "probe/frame.h"
#include "probe/resample.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;

glm::dvec3 smooth(glm::dvec3 d) { return glm::dvec3(1.0) + 0.5 * d; }  // paper-frame d

// `name` tells the probe apart: one cache key must always name the same pixels.
PreviewRequest backgroundRequest(const std::string& name, const Image& probeImage, Layout layout, Frame frame,
                                 int size) {
    PreviewRequest request;
    request.size = size;
    request.background = true;
    request.backgroundEquirect = std::make_shared<Image>(resampleToEquirect(probeImage, layout, frame));
    request.backgroundKey = name + "/" + std::string(layoutName(layout)) + "/" + std::string(frameName(frame));
    request.output = Output::LinearFloat;
    return request;
}

TEST(Background, ShowsTheRadianceInTheViewDirectionOfTheFrame) {
    const Image source = probeImage(Layout::Equirect, 512, 256, smooth);
    const int size = 64;
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        const RenderResult r = sharedRenderer().renderNow(backgroundRequest("smooth", source, Layout::Equirect, frame, size));
        ASSERT_TRUE(r.ok()) << r.error;
        double worst = 0.0;
        int outside = 0;
        for (int row = 0; row < size; ++row) {
            for (int column = 0; column < size; ++column) {
                const glm::dvec2 p = pixelPosition(column, row, size);
                if (glm::dot(p, p) < 1.0 + 1e-5) continue;
                ++outside;
                // The direction is in `frame`; the probe's function is over paper directions.
                const glm::dvec3 expected = smooth(fromPaperFrame(backgroundDirection(p), frame));
                const float* px = floatPixel(r, column, row);
                for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(px[k] - expected[k]));
                EXPECT_EQ(px[3], 1.0f);
            }
        }
        EXPECT_GT(outside, size * size / 8);
        // Half floats, a 1.4 degree box filter and bilinear lookups of a linear function.
        EXPECT_LT(worst, 5e-3) << frameName(frame);
    }
}

// A bright spot placed where the top-left corner looks, for each layout: the corner shows it,
// the opposite corner does not, and the PNG's corner is opaque and bright.
TEST(Background, SpotBehindTheTopLeftCornerInEveryLayout) {
    const int size = 64;
    const glm::dvec2 corner = pixelPosition(2, 2, size);
    struct Case {
        Layout layout;
        int width, height;
    };
    for (Case c : {Case{Layout::Equirect, 512, 256}, Case{Layout::Angular, 256, 256}, Case{Layout::Cross, 256, 192}}) {
        for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
            const glm::dvec3 spot = fromPaperFrame(backgroundDirection(corner), frame);  // paper frame
            const Image source = probeImage(c.layout, c.width, c.height,
                                            [&](glm::dvec3 d) { return spotRadiance(spot, d); });
            PreviewRequest request = backgroundRequest("spot", source, c.layout, frame, size);
            const RenderResult r = sharedRenderer().renderNow(request);
            ASSERT_TRUE(r.ok()) << r.error;
            const std::string what = std::string(layoutName(c.layout)) + " " + std::string(frameName(frame));
            EXPECT_GT(floatPixel(r, 2, 2)[0], 20.0f) << what;
            EXPECT_LT(floatPixel(r, size - 3, size - 3)[0], 0.1f) << what;
            EXPECT_LT(floatPixel(r, size - 3, 2)[0], 0.1f) << what << " (mirror image)";

            request.output = Output::Png;
            const RenderResult png = sharedRenderer().renderNow(request);
            ASSERT_TRUE(png.ok()) << png.error;
            const Rgba8 image = decodePng(png.png);
            EXPECT_EQ(image.at(2, 2)[3], 255);
            EXPECT_EQ(image.at(2, 2)[0], 255) << what;
            const int dim = int(std::lround(255.0 * srgbEncode(0.05)));
            EXPECT_NEAR(image.at(size - 3, size - 3)[0], dim, 2) << what;
        }
    }
}

TEST(Background, ExposureAndTonemapApplyToTheBackgroundToo) {
    const Image source = probeImage(Layout::Equirect, 64, 32, [](glm::dvec3) { return glm::dvec3(0.25); });
    PreviewRequest request = backgroundRequest("flat", source, Layout::Equirect, Frame::ThreeJs, 16);
    request.exposureEv = 1.0;
    request.output = Output::Png;
    const RenderResult r = sharedRenderer().renderNow(request);
    ASSERT_TRUE(r.ok()) << r.error;
    const Rgba8 image = decodePng(r.png);
    EXPECT_NEAR(image.at(0, 0)[0], 255.0 * srgbEncode(0.5), 1.0);
}

}  // namespace
}  // namespace probe::render
