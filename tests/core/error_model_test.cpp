// The error model (error_model.h): the irradiance errors of an all-zero image are finite, and
// the tolerance mode's estimate bounds the coefficient error it actually makes, on the real
// probes (skipped with a message when ../shared/probes is absent).
#include "probe/error_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "probe/decode.h"
#include "probe/layout.h"
#include "probe/probe.h"
#include "probe/projection.h"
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

TEST(ErrorModel, ToleranceEstimateBoundsTheActualErrorOnTheRealProbes) {
    const std::string dir = std::string(PROBE_SHARED_DIR) + "/probes";
    if (!std::filesystem::exists(dir))
        GTEST_SKIP() << "no real probes at " << dir << " (../shared/probes is absent)";
    int checked = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        const std::string ext = e.path().extension().string();
        if ((ext != ".hdr" && ext != ".exr") ||
            e.path().string().find("_cube") != std::string::npos)
            continue;
        std::ifstream in(e.path(), std::ios::binary);
        const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                              std::istreambuf_iterator<char>());
        const Decoded d = decodeImage(bytes, {});
        const Layout layout = chooseLayout(std::nullopt, d.image.width, d.image.height).layout;
        const Projection full = project(d.image, layout, 2);
        for (double tol : {3e-2, 1e-2, 1e-3, 1e-4}) {
            const ToleranceResult t = projectWithTolerance(d.image, layout, tol, {});
            const double actual = relativeCoefficientError(t.projection.radiance, full.radiance);
            EXPECT_LE(actual, t.estimate + 1e-6)
                << e.path() << " tolerance " << tol << " level " << t.level;
            EXPECT_LE(t.estimate, tol) << e.path();
            ++checked;
        }
    }
    EXPECT_GT(checked, 0);
}

}  // namespace
