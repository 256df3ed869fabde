// Internal to core: a whole Radiance image decoded by row blocks on every core (decodeImage,
// and through it previews and cube faces), with decode.cpp's limits and pixel rules.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "probe/decode.h"

namespace probe::detail {

// nullopt: not a file radiance.h takes (the caller goes to OpenImageIO). Throws Error as
// decodeImage: TooLarge from the header, before any pixel is decoded; Unusable.
std::optional<Decoded> decodeRadiance(std::span<const std::uint8_t> bytes,
                                      const DecodeOptions& options);

}  // namespace probe::detail
