// resampleToEquirect: conventions (frame, layout) and filtering.
#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "probe/error.h"
#include "probe/frame.h"
#include "probe/resample.h"
#include "render_test_support.h"

namespace probe {
namespace {

using render::test::probeImage;

// Direction (paper frame) that result texel (x, y) of a resample in `frame` shows: the
// three.js equirect direction read in `frame`.
glm::dvec3 shownDirection(Frame frame, int width, int height, int x, int y) {
    const double pi = std::acos(-1.0);
    const double phi = 2.0 * pi * (x + 0.5) / width - pi;
    const double theta = pi * (y + 0.5) / height;
    const glm::dvec3 inFrame(std::cos(phi) * std::sin(theta), std::cos(theta), std::sin(phi) * std::sin(theta));
    return fromPaperFrame(inFrame, frame);
}

glm::dvec3 smooth(glm::dvec3 d) { return glm::dvec3(1.0) + 0.5 * d; }

struct LayoutCase {
    Layout layout;
    int width, height;
};

class ResampleLayouts : public ::testing::TestWithParam<LayoutCase> {};

TEST_P(ResampleLayouts, EveryTexelShowsItsDirectionInBothFrames) {
    const LayoutCase c = GetParam();
    const Image source = probeImage(c.layout, c.width, c.height, smooth);
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        const Image out = resampleToEquirect(source, c.layout, frame, 64, 32);
        ASSERT_EQ(out.width, 64);
        ASSERT_EQ(out.height, 32);
        double worst = 0.0;
        for (int y = 0; y < out.height; ++y) {
            for (int x = 0; x < out.width; ++x) {
                const glm::dvec3 expected = smooth(shownDirection(frame, 64, 32, x, y));
                const float* got = out.texel(x, y);
                for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(got[k] - expected[k]));
            }
        }
        // A box filter over a 5.6 degree cell, or nearest lookups in a coarse source.
        EXPECT_LT(worst, 0.03) << layoutName(c.layout) << " " << frameName(frame);
    }
}

TEST_P(ResampleLayouts, ConstantStaysConstant) {
    const LayoutCase c = GetParam();
    const Image source = probeImage(c.layout, c.width, c.height, [](glm::dvec3) { return glm::dvec3(2.0, 3.0, 4.0); });
    const Image out = resampleToEquirect(source, c.layout, Frame::ThreeJs, 32, 16);
    for (std::size_t i = 0; i < out.rgb.size(); i += 3) {
        ASSERT_NEAR(out.rgb[i], 2.0f, 1e-5);
        ASSERT_NEAR(out.rgb[i + 1], 3.0f, 1e-5);
        ASSERT_NEAR(out.rgb[i + 2], 4.0f, 1e-5);
    }
}

INSTANTIATE_TEST_SUITE_P(Layouts, ResampleLayouts,
                         ::testing::Values(LayoutCase{Layout::Equirect, 512, 256},
                                           LayoutCase{Layout::Equirect, 32, 16},
                                           LayoutCase{Layout::Angular, 256, 256},
                                           LayoutCase{Layout::MirrorBall, 256, 256},
                                           LayoutCase{Layout::Cross, 256, 192},
                                           LayoutCase{Layout::Cross, 96, 128},
                                           LayoutCase{Layout::Strip, 384, 64}),
                         [](const auto& testInfo) {
                             return std::string(layoutName(testInfo.param.layout)) + "_" +
                                    std::to_string(testInfo.param.width) + "x" + std::to_string(testInfo.param.height);
                         });

TEST(Resample, EquirectInThreeJsIsAPlainDownsampleAndPaperItsMirror) {
    Image source(8, 4);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) source.texel(x, y)[0] = float(10 * y + x);
    }
    const Image same = resampleToEquirect(source, Layout::Equirect, Frame::ThreeJs, 8, 4);
    const Image mirror = resampleToEquirect(source, Layout::Equirect, Frame::Paper, 8, 4);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 8; ++x) {
            EXPECT_FLOAT_EQ(same.texel(x, y)[0], source.texel(x, y)[0]) << x << "," << y;
            // paper x = -threejs x: phi -> pi - phi, i.e. column x -> W/2 - 1 - x (mod W).
            const int mirrored = (8 / 2 - 1 - x + 8) % 8;
            EXPECT_FLOAT_EQ(mirror.texel(x, y)[0], source.texel(mirrored, y)[0]) << x << "," << y;
        }
    }
}

TEST(Resample, FineDetailIsAveragedNotAliased) {
    // A 1-texel checkerboard 16 times finer than the result averages to about its mean.
    Image source(1024, 512);
    for (int y = 0; y < 512; ++y) {
        for (int x = 0; x < 1024; ++x) source.texel(x, y)[0] = float((x + y) % 2);
    }
    const Image out = resampleToEquirect(source, Layout::Equirect, Frame::ThreeJs, 64, 32);
    for (int y = 4; y < 28; ++y) {
        for (int x = 0; x < 64; ++x) ASSERT_NEAR(out.texel(x, y)[0], 0.5, 0.2) << x << "," << y;
    }
}

TEST(Resample, RejectsSizesThatAreNotTwoToOne) {
    const Image source(8, 4);
    EXPECT_THROW(resampleToEquirect(source, Layout::Equirect, Frame::ThreeJs, 10, 4), Error);
    EXPECT_THROW(resampleToEquirect(source, Layout::Equirect, Frame::ThreeJs, 0, 0), Error);
}

}  // namespace
}  // namespace probe
