// The error model (error_model.h): the irradiance errors of an all-zero image are finite.
#include "probe/error_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "probe/probe.h"
#include "probe/window.h"
#include "projection_cases.h"

namespace {

using namespace probe;
using probe_test::describe;
using probe_test::LayoutCase;
using probe_test::sweptShapes;

TEST(ErrorModel, AllZeroImagesGiveFiniteErrorsAndNoNegativeIrradiance) {
    for (const LayoutCase& s : sweptShapes()) {
        const Image im(s.width, s.height);
        ProbeOptions o;
        o.layout = s.layout;
        o.window = Window::Dering;
        const ProbeResult r = analyzeImage(im, o);
        for (int order = 0; order <= kMaxOrder; ++order) {
            EXPECT_TRUE(std::isfinite(r.stats.irradianceError.byOrder[order].mean)) << describe(s);
            EXPECT_TRUE(std::isfinite(r.stats.irradianceError.byOrder[order].max)) << describe(s);
        }
        EXPECT_EQ(r.stats.minIrradianceAfter, 0.0) << describe(s);
    }
}

}  // namespace
