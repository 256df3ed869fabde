// Internal to core: OpenEXR files that openexr.h takes, decoded by row blocks on every core
// (block_analysis.h): projected as they decode (analyzeProbe) or whole (decodeImage). Each
// worker thread opens the file for itself and reads whole chunks.
#pragma once

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <optional>
#include <span>

#include "probe/decode.h"
#include "probe/probe.h"

namespace probe::detail {

// nullopt: a file openexr.h does not take, or one on which OpenEXR failed (corrupt or
// truncated): the caller goes to OpenImageIO, which decodes or refuses it with its own words.
// `spec` is OpenImageIO's of the opened bytes; `timings.decodeMs` the time spent opening.
// Throws Error as analyzeProbe (TooLarge from the header, Unusable).
std::optional<ProbeResult> analyzeOpenExr(std::span<const std::uint8_t> bytes,
                                          const OIIO::ImageSpec& spec, const ProbeOptions& options,
                                          Timings timings);

// The same for decodeImage. Throws Error as decodeImage.
std::optional<Decoded> decodeOpenExr(std::span<const std::uint8_t> bytes,
                                     const OIIO::ImageSpec& spec, const DecodeOptions& options);

}  // namespace probe::detail
