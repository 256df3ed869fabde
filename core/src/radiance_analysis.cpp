// Fused Radiance decode and projection (radiance_analysis.h).
#include "radiance_analysis.h"

#include <chrono>

#include "probe/elapsed.h"
#include "radiance_decode.h"

namespace probe::detail {

std::optional<ProbeResult> analyzeRadiance(std::span<const std::uint8_t> bytes,
                                           const ProbeOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<RadianceScan> scan = scanRadianceFile(bytes, options.decode.limits);
    if (!scan) return std::nullopt;
    Timings timings;
    timings.decodeMs = msSince(t0);
    return analyzeBlocks(radianceRowBlocks(bytes, *scan), options, timings);
}

}  // namespace probe::detail
