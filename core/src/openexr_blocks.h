// Internal to core: OpenEXR files that openexr.h takes, as a row-block source
// (block_analysis.h): each worker thread opens the file for itself and reads whole chunks.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "block_analysis.h"
#include "probe/decode.h"

namespace probe::detail {

// nullopt: a file openexr.h does not take (the caller goes to OpenImageIO). The header must
// have been walked (decode.cpp). Throws TooLarge (a size over the limits). Its rows throw
// OpenExrFailure when OpenEXR fails on the file (corrupt or truncated): the caller then goes
// to OpenImageIO, which decodes or refuses it with its own words. `bytes` outlive the source.
std::optional<RowBlockSource> openExrSource(std::span<const std::uint8_t> bytes,
                                            const DecodeLimits& limits);

}  // namespace probe::detail
