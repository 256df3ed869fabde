// The straightforward projection, the baseline of the benchmarks: per pixel its direction by
// trigonometry, its solid angle, the nine basis functions and the sums, all in double, one
// thread. Equirect and angular compute the geometry inline; the other layouts ask
// texelGeometry() per texel.
#pragma once

#include <vector>

#include "probe/image.h"
#include "probe/layout.h"

namespace probe_bench {

// The 27 radiance coefficients L[k * 3 + c] (paper frame, k = l*l + l + m) of order 2.
std::vector<double> seedTrigLoop(const probe::Image& image, probe::Layout layout);

}  // namespace probe_bench
