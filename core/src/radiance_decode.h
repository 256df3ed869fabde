// Internal to core: a whole Radiance image decoded by row blocks on every core (decodeImage,
// and through it previews and cube faces), with decode.cpp's limits and pixel rules; and the
// scan and row blocks that radiance_analysis.h projects as they decode.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "block_analysis.h"
#include "probe/decode.h"
#include "radiance.h"

namespace probe::detail {

// The scanlines of a file radiance.h takes (nullopt: one it does not), once its header is
// within `limits` (TooLarge otherwise, before any pixel is decoded).
std::optional<RadianceScan> scanRadianceFile(std::span<const std::uint8_t> bytes,
                                             const DecodeLimits& limits);

// The scanned file as row blocks (block_analysis.h); `bytes` and `scan` outlive the source.
RowBlockSource radianceRowBlocks(std::span<const std::uint8_t> bytes, const RadianceScan& scan);

// nullopt: not a file radiance.h takes (the caller goes to OpenImageIO). Throws Error as
// decodeImage: TooLarge from the header, before any pixel is decoded; Unusable.
std::optional<Decoded> decodeRadiance(std::span<const std::uint8_t> bytes,
                                      const DecodeOptions& options);

}  // namespace probe::detail
