// Internal to core: a Radiance upload decoded and projected together (analyzeProbe). The
// scanline offsets are found in one cheap pass (radiance.h); then each thread decodes a block
// of rows into its own cache-hot buffer and adds it to the projector and to the error model's
// copy straight away: no full float image. Blocks are whole chunks of the projector and whole
// coarse rows of the copy, so the sums are those of the whole-image path bit for bit, for
// every thread count.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "probe/probe.h"

namespace probe::detail {

// nullopt: not a file radiance.h takes (the caller goes to OpenImageIO). Throws Error as
// analyzeProbe. Not for tolerance > 0 or layout=faces (they need the whole image).
std::optional<ProbeResult> analyzeRadiance(std::span<const std::uint8_t> bytes,
                                           const ProbeOptions& options);

}  // namespace probe::detail
