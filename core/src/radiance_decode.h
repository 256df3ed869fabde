// Internal to core: a Radiance file that radiance.h takes, as a row-block source
// (block_analysis.h): the scanline offsets are found in one cheap pass, then any block of rows
// decodes on its own, on every core.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "block_analysis.h"
#include "probe/decode.h"

namespace probe::detail {

// nullopt: not a file radiance.h takes (the caller goes to OpenImageIO). Throws TooLarge from
// the header, before any pixel is decoded. `bytes` outlive the source.
std::optional<RowBlockSource> radianceSource(std::span<const std::uint8_t> bytes,
                                             const DecodeLimits& limits);

}  // namespace probe::detail
