// Elapsed time and medians, as every benchmark table here reports them.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

#include "probe/elapsed.h"

namespace probe::bench {

using Clock = std::chrono::steady_clock;

// msSince: probe/elapsed.h, as the library's own stage timings.
using probe::msSince;

// The median of the values (the mean of the two middle ones for an even count); 0 for none.
inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace probe::bench
