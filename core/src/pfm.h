// Internal to core: PFM (portable float map) read from memory without OpenImageIO, for the
// files that are unambiguous: "PF" (RGB) or "Pf" (grey), width and height in decimal, a scale
// of 1 or -1 (little-endian when negative), each field after one or more blanks (space, tab,
// CR, LF), one blank after the scale, then exactly width x height x channels float32 values,
// rows bottom-up. Anything else (comments, another scale, bytes missing or left over) is left
// to OpenImageIO. Rows come out top-down, grey copied to R, G and B: the floats of
// OpenImageIO's reader (which flips PFM rows and multiplies by the scale's magnitude).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "block_analysis.h"
#include "probe/decode.h"
#include "probe/probe.h"

namespace probe::detail {

struct PfmHeader {
    int width = 0, height = 0;
    int channels = 3;  // 3 (PF) or 1 (Pf)
    bool bigEndian = false;
    std::size_t dataStart = 0;
    std::uint64_t dataBytes() const {
        return std::uint64_t(width) * std::uint64_t(height) * std::uint64_t(channels) * 4;
    }
};

// The header when it has the form above (whatever the size of the data), else nullopt.
std::optional<PfmHeader> readPfmHeader(std::span<const std::uint8_t> bytes);

// The header of a file this reader takes: the form above and exactly its pixels' bytes, once
// within `limits` (TooLarge otherwise, before any pixel is read). nullopt: not taken.
std::optional<PfmHeader> takePfm(std::span<const std::uint8_t> bytes, const DecodeLimits& limits);

// The file as row blocks (block_analysis.h); `bytes` outlive the source.
RowBlockSource pfmRowBlocks(std::span<const std::uint8_t> bytes, const PfmHeader& header);

}  // namespace probe::detail
