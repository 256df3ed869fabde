// Projection of a probe onto the SH basis (eq. 1-2 of the paper, as prefilter.c but with
// exact texel solid angles): L_lm = sum over texels of L(texel) Y_lm(dir) dOmega(texel),
// accumulated in double. The same pass gathers the statistics of the probe.
#pragma once

#include <glm/vec3.hpp>

#include "probe/coefficients.h"
#include "probe/image.h"
#include "probe/layout.h"

namespace probe {

struct ProjectionStats {
    glm::dvec3 min{0.0}, max{0.0};  // over texels that map to a direction
    glm::dvec3 mean{0.0};           // solid-angle weighted: (1/4pi) integral of L
    double solidAngleSum = 0.0;     // self-check: 4 pi for every layout and size
    glm::dvec3 peakDirection{0.0};  // paper frame: the texel of largest luminance
    double peakLuminance = 0.0;     // Rec. 709 luminance of that texel
    std::size_t texels = 0;         // texels that map to a direction
};

struct Projection {
    RadianceSH radiance;  // paper frame
    ProjectionStats stats;
};

// `order` in 0..kMaxOrder. The image must have a shape the layout accepts (chooseLayout).
// Rows are summed in fixed chunks combined in order, so the result is bit-identical whatever
// `threads` is (0: one per hardware thread).
Projection project(const Image& image, Layout layout, int order, int threads = 0);

}  // namespace probe
