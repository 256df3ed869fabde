// Elapsed wall time in milliseconds: the unit of every stage timing the library, the renderer,
// the server and the benchmarks report (ProbeTimings, PreviewTimings, timings_ms).
#pragma once

#include <chrono>

namespace probe {

// Milliseconds on the steady clock since `start`.
inline double msSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace probe
