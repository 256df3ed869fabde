// Resampling any layout into a small equirect image (resample.h). Texel (x, y) of the result
// shows the equirect direction read in the requested frame: with frame = threejs the result,
// projected as an equirect probe, has the source's coefficients; with frame = paper, the
// coefficients mirrored in x.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "probe/coefficients.h"
#include "probe/error.h"
#include "probe/projection.h"
#include "probe/resample.h"
#include "layout_cases.h"
#include "reference.h"

namespace {

using probe::Layout;
using probe_test::dvec3;
using probe_test::LayoutCase;

std::vector<LayoutCase> sources() {
    return {{Layout::Equirect, 256, 128}, {Layout::Angular, 192, 192}, {Layout::MirrorBall, 192, 192},
            {Layout::Cross, 192, 144},    {Layout::Cross, 144, 192},   {Layout::Strip, 288, 48}};
}

probe_test::Environment lobe() {
    const dvec3 axis = glm::normalize(dvec3(-0.6, 0.3, 0.5));
    return [axis](dvec3 d) { return dvec3(0.5, 0.4, 0.3) + dvec3(3.0, 2.0, 1.0) * std::exp(3.0 * (glm::dot(d, axis) - 1.0)); };
}

double relativeError(const probe::RadianceSH& a, const probe::RadianceSH& b) {
    double err = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < a.L.size(); ++k) {
        err = std::max(err, glm::length(a.L[k] - b.L[k]));
        scale = std::max(scale, glm::length(b.L[k]));
    }
    return err / scale;
}

TEST(ResampleToEquirect, KeepsAConstantEnvironment) {
    for (const LayoutCase& c : sources()) {
        const probe::Image source = probe_test::renderEnvironment(c.layout, c.width, c.height,
                                                                  [](dvec3) { return dvec3(2.0, 1.0, 0.5); }, 1);
        const probe::Image out = probe::resampleToEquirect(source, c.layout, probe::Frame::ThreeJs, 64, 32);
        ASSERT_EQ(out.width, 64);
        ASSERT_EQ(out.height, 32);
        for (std::size_t i = 0; i < out.rgb.size(); i += 3) {
            ASSERT_NEAR(out.rgb[i], 2.0f, 1e-5f) << probe::layoutName(c.layout) << " texel " << i / 3;
            ASSERT_NEAR(out.rgb[i + 2], 0.5f, 1e-5f) << probe::layoutName(c.layout);
        }
    }
}

// The resampled image, projected as an equirect probe, keeps the coefficients: to 3e-3 of the
// largest (nearest lookups on a 128x64 grid blur a smooth lobe by about a texel; measured
// 1.6e-4 to 6.9e-4). A frame mixed up moves L11, L2-2 and L21 by twice their size.
TEST(ResampleToEquirect, ThreeJsFrameKeepsTheCoefficientsPaperFrameMirrorsThem) {
    for (const LayoutCase& c : sources()) {
        const probe::Image source = probe_test::renderEnvironment(c.layout, c.width, c.height, lobe(), 2);
        const probe::RadianceSH original = probe::project(source, c.layout, 2).radiance;
        const probe::Image three = probe::resampleToEquirect(source, c.layout, probe::Frame::ThreeJs, 128, 64);
        const probe::Image paper = probe::resampleToEquirect(source, c.layout, probe::Frame::Paper, 128, 64);
        const probe::RadianceSH fromThree = probe::project(three, Layout::Equirect, 2).radiance;
        const probe::RadianceSH fromPaper = probe::project(paper, Layout::Equirect, 2).radiance;
        const double e1 = relativeError(fromThree, original);
        const double e2 = relativeError(fromPaper, probe::toFrame(original, probe::Frame::ThreeJs));
        std::printf("%-10s %dx%d: threejs %.2e, paper (mirrored) %.2e\n", std::string(probe::layoutName(c.layout)).c_str(),
                    c.width, c.height, e1, e2);
        EXPECT_LE(e1, 3e-3) << probe::layoutName(c.layout);
        EXPECT_LE(e2, 3e-3) << probe::layoutName(c.layout);
    }
}

TEST(ResampleToEquirect, RejectsSizesThatAreNotTwoToOne) {
    const probe::Image source(64, 32);
    for (auto [w, h] : {std::pair{64, 64}, std::pair{0, 0}, std::pair{63, 32}}) {
        try {
            probe::resampleToEquirect(source, Layout::Equirect, probe::Frame::ThreeJs, w, h);
            ADD_FAILURE() << w << "x" << h << " accepted";
        } catch (const probe::Error& e) {
            EXPECT_EQ(e.kind(), probe::ErrorKind::BadParameter);
            EXPECT_EQ(e.code(), "bad_size");
        }
    }
}

}  // namespace
