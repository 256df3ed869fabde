// The removed `tolerance=EPS` mode, kept here so that its measurement (tolerance_rows.h) can be
// rerun: a pyramid of 2x box-filtered levels (error_model.h's boxDownsample) down to 8 texels
// across, and the coarsest level k whose estimate 2 max|L(k) - L(k-1)| / max|L(k-1)| is within
// EPS is projected; full resolution when none is.
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include "probe/error_model.h"
#include "probe/projection.h"

namespace probe::bench {

struct ToleranceLevel {
    Projection projection;  // of the level used
    int level = 0;          // 0: full resolution; k: box-filtered by 2^k
    int width = 0, height = 0;
    double estimate = 0.0;
};

inline ToleranceLevel projectWithinTolerance(const Image& image, Layout layout, double eps,
                                             const ProjectOptions& options) {
    if (layout == Layout::Faces) layout = Layout::Strip;
    // Texels across: of a face for the cube layouts, the shorter side otherwise.
    auto across = [&](const Image& im) {
        if (layout == Layout::Cross) return im.width > im.height ? im.width / 4 : im.width / 3;
        return std::min(im.width, im.height);
    };
    std::vector<Image> levels;
    levels.push_back(image);
    while (across(levels.back()) >= 8 &&
           canDownsample(layout, levels.back().width, levels.back().height, 2))
        levels.push_back(boxDownsample(levels.back(), layout, 2));
    std::vector<std::optional<Projection>> projected(levels.size());
    auto get = [&](std::size_t k) -> const Projection& {
        if (!projected[k]) projected[k] = project(levels[k], layout, options);
        return *projected[k];
    };
    for (std::size_t k = levels.size() - 1; k >= 1; --k) {
        const double estimate =
            2.0 * relativeCoefficientError(get(k).radiance, get(k - 1).radiance);
        if (estimate <= eps) return {get(k), int(k), levels[k].width, levels[k].height, estimate};
    }
    return {get(0), 0, image.width, image.height, 0.0};
}

}  // namespace probe::bench
