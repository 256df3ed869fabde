// Elapsed time and medians, as every benchmark table here reports them.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace probe::bench {

using Clock = std::chrono::steady_clock;

// Milliseconds since t0.
inline double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The median of the values (the mean of the two middle ones for an even count); 0 for none.
inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace probe::bench
