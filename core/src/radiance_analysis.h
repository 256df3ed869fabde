// Internal to core: a Radiance upload decoded and projected together (analyzeProbe). The
// scanline offsets are found in one cheap pass (radiance.h); then the row blocks are decoded
// and projected on every core (block_analysis.h): no full float image, the same bits as the
// whole-image path for every thread count.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "probe/probe.h"

namespace probe::detail {

// nullopt: not a file radiance.h takes (the caller goes to OpenImageIO). Throws Error as
// analyzeProbe. Not for sun=1 or layout=faces (they need the whole image).
std::optional<ProbeResult> analyzeRadiance(std::span<const std::uint8_t> bytes,
                                           const ProbeOptions& options);

}  // namespace probe::detail
