// What the tests of the fast projection share (projection tables, Projector, error model,
// and the speed suite's stability tests): noise images, the shapes they sweep, and the
// per-texel double projection they compare with.
#pragma once

#include <cstdint>
#include <vector>

#include "layout_cases.h"
#include "probe/image.h"
#include "probe/layout.h"
#include "probe/projection.h"

namespace probe_test {

// The per-texel double oracle (GeometrySource::PerTexel: texelGeometry and shEvaluate per
// texel, summed in double), independent of the fast path's tables, lanes and kernels.
inline probe::RadianceSH perTexelOracle(const probe::Image& im, probe::Layout layout,
                                        int order = 2) {
    probe::ProjectOptions o;
    o.order = order;
    o.geometry = probe::GeometrySource::PerTexel;
    o.precision = probe::SumPrecision::Double;
    return probe::project(im, layout, o).radiance;
}

// Uniform noise in [0, 1) (xorshift32 from `seed`), the same for a seed on every machine.
inline probe::Image noiseImage(int w, int h, std::uint32_t seed = 7) {
    probe::Image im(w, h);
    for (float& v : im.rgb) {
        seed ^= seed << 13, seed ^= seed >> 17, seed ^= seed << 5;
        v = float(seed >> 8) / 16777216.0f;
    }
    return im;
}

// Every layout from the smallest image it accepts to a few hundred texels, even and odd.
inline const std::vector<LayoutCase>& sweptShapes() {
    using probe::Layout;
    static const std::vector<LayoutCase> s = {
        {Layout::Equirect, 2, 1},     {Layout::Equirect, 6, 3},       {Layout::Equirect, 130, 65},
        {Layout::Equirect, 512, 256}, {Layout::Angular, 1, 1},        {Layout::Angular, 2, 2},
        {Layout::Angular, 33, 33},    {Layout::Angular, 300, 300},    {Layout::MirrorBall, 1, 1},
        {Layout::MirrorBall, 65, 65}, {Layout::MirrorBall, 258, 258}, {Layout::Cross, 4, 3},
        {Layout::Cross, 60, 45},      {Layout::Cross, 45, 60},        {Layout::Strip, 6, 1},
        {Layout::Strip, 90, 15},      {Layout::Strip, 16, 96},        {Layout::Faces, 78, 13},
    };
    return s;
}

}  // namespace probe_test
