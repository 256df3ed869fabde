// Internal to core: OpenEXR files that openexr.h takes, decoded by row blocks on every core
// (block_analysis.h): projected as they decode (analyzeProbe) or whole (decodeImage). Each
// worker thread opens the file for itself and reads whole chunks.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "probe/decode.h"
#include "probe/probe.h"

namespace probe::detail {

// nullopt: a file openexr.h does not take, or one on which OpenEXR failed (corrupt or
// truncated): the caller goes to OpenImageIO, which decodes or refuses it with its own words.
// The header is walked first (decode.cpp). `timings.decodeMs`: the time spent before.
// Throws Error as analyzeProbe (TooLarge from the header, Unusable).
std::optional<ProbeResult> analyzeOpenExr(std::span<const std::uint8_t> bytes,
                                          const ProbeOptions& options, Timings timings);

// The same for decodeImage. Throws Error as decodeImage.
std::optional<Decoded> decodeOpenExr(std::span<const std::uint8_t> bytes,
                                     const DecodeOptions& options);

}  // namespace probe::detail
