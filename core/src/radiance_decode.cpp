// Whole Radiance images by row blocks (radiance_decode.h).
#include "radiance_decode.h"

#include "image_input.h"

namespace probe::detail {

std::optional<RadianceScan> scanRadianceFile(std::span<const std::uint8_t> bytes,
                                             const DecodeLimits& limits) {
    const std::optional<RadianceHeader> header = readRadianceHeader(bytes);
    if (!header) return std::nullopt;
    checkLimits(std::uint64_t(header->width), std::uint64_t(header->height), limits);
    return scanRadiance(bytes, *header);
}

RowBlockSource radianceRowBlocks(std::span<const std::uint8_t> bytes, const RadianceScan& scan) {
    RowBlockSource source;
    source.width = scan.header.width;
    source.height = scan.header.height;
    source.rows = [bytes, &scan](int, int y0, int count, float* rgb, RowScratch& s) {
        decodeRadianceRows(bytes, scan, y0, count, rgb, s.bytes);
    };
    source.finiteNonNegative = true;  // rgbeToFloat: a byte times a factor of 0 or 2^(e - 136)
    return source;
}

std::optional<Decoded> decodeRadiance(std::span<const std::uint8_t> bytes,
                                      const DecodeOptions& options) {
    const std::optional<RadianceScan> scan = scanRadianceFile(bytes, options.limits);
    if (!scan) return std::nullopt;
    const int w = scan->header.width, h = scan->header.height;
    return decodeBlocks(radianceRowBlocks(bytes, *scan), options, {w, h, 3, "hdr"});
}

}  // namespace probe::detail
