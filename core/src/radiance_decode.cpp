// Whole Radiance images by row blocks (radiance_decode.h).
#include "radiance_decode.h"

#include "block_analysis.h"
#include "image_input.h"
#include "radiance.h"

namespace probe::detail {

std::optional<Decoded> decodeRadiance(std::span<const std::uint8_t> bytes,
                                      const DecodeOptions& options) {
    const std::optional<RadianceHeader> header = readRadianceHeader(bytes);
    if (!header) return std::nullopt;
    const int w = header->width, h = header->height;
    checkLimits(std::uint64_t(w), std::uint64_t(h), options.limits);
    const std::optional<RadianceScan> scan = scanRadiance(bytes, *header);
    if (!scan) return std::nullopt;
    RowBlockSource source;
    source.width = w;
    source.height = h;
    source.rows = [&](int, int y0, int count, float* rgb, RowScratch& s) {
        decodeRadianceRows(bytes, *scan, y0, count, rgb, s.bytes);
    };
    source.finiteNonNegative = true;  // rgbeToFloat: a byte times a factor of 0 or 2^(e - 136)
    return decodeBlocks(source, options, {w, h, 3, "hdr"});
}

}  // namespace probe::detail
