// Fused Radiance decode and projection (radiance_analysis.h).
#include "radiance_analysis.h"

#include <chrono>

#include "block_analysis.h"
#include "image_input.h"
#include "radiance.h"
#include "probe/elapsed.h"

namespace probe::detail {

std::optional<ProbeResult> analyzeRadiance(std::span<const std::uint8_t> bytes,
                                           const ProbeOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<RadianceHeader> header = readRadianceHeader(bytes);
    if (!header) return std::nullopt;
    checkLimits(std::uint64_t(header->width), std::uint64_t(header->height), options.decode.limits);
    const std::optional<RadianceScan> scan = scanRadiance(bytes, *header);
    if (!scan) return std::nullopt;
    Timings timings;
    timings.decodeMs = msSince(t0);
    RowBlockSource source;
    source.width = header->width;
    source.height = header->height;
    source.rows = [&](int, int y0, int count, float* rgb, RowScratch& s) {
        decodeRadianceRows(bytes, *scan, y0, count, rgb, s.bytes);
    };
    source.finiteNonNegative = true;  // rgbeToFloat: a byte times a factor of 0 or 2^(e - 136)
    return analyzeBlocks(source, options, timings);
}

}  // namespace probe::detail
