// Internal to core: Radiance RGBE (.hdr) read from memory without OpenImageIO, for the files
// that are unambiguous: a "#?" first line, header lines, a blank line, "-Y H +X W", then
// scanlines that are all new-style run-length encoded, or all flat. Anything else (other
// orientations, XYZE, old-style runs, mixed scanline kinds, a run that overruns its scanline,
// a truncated file, a header line of odd length or bytes) is left to OpenImageIO, which
// decodes it or refuses it as it does any file: this reader never guesses.
//
// Pixels are Greg Ward's RGBE: (r, g, b, e) -> (r, g, b) 2^(e - 136), and black for e = 0,
// an 8-bit mantissa times OpenImageIO's factor for e (its table of 2^(e - 136) with 8
// significant digits: the power of two but for three exponents), so the floats are those of
// OpenImageIO's reader bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace probe::detail {

struct RadianceHeader {
    int width = 0, height = 0;
    std::size_t dataStart = 0;  // the first byte of the first scanline
};

// The header, or nullopt when the file is not one this reader takes.
std::optional<RadianceHeader> readRadianceHeader(std::span<const std::uint8_t> bytes);

struct RadianceScan {
    RadianceHeader header;
    bool rle = false;                  // all scanlines run-length encoded (else all flat)
    std::vector<std::size_t> offsets;  // height + 1: where each scanline starts, then the end
};

// One pass over the scanlines' run headers (not their pixels), checking every run against its
// scanline and the bytes left: where each scanline starts, or nullopt when any is outside
// this reader (the whole file then goes to OpenImageIO).
std::optional<RadianceScan> scanRadiance(std::span<const std::uint8_t> bytes,
                                         const RadianceHeader& header);

// Scanlines y0 .. y0 + count - 1 of a scanned file as RGB floats (3 per texel, row-major).
// `planes` is scratch (4 x width bytes), reused between calls.
void decodeRadianceRows(std::span<const std::uint8_t> bytes, const RadianceScan& scan, int y0,
                        int count, float* rgb, std::vector<std::uint8_t>& planes);

}  // namespace probe::detail
