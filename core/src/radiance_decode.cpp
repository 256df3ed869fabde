// Radiance files by row blocks (radiance_decode.h).
#include "radiance_decode.h"

#include <memory>

#include "image_input.h"
#include "radiance.h"

namespace probe::detail {

std::optional<RowBlockSource> radianceSource(std::span<const std::uint8_t> bytes,
                                             const DecodeLimits& limits) {
    const std::optional<RadianceHeader> header = readRadianceHeader(bytes);
    if (!header) return std::nullopt;
    checkLimits(std::uint64_t(header->width), std::uint64_t(header->height), limits);
    std::optional<RadianceScan> scanned = scanRadiance(bytes, *header);
    if (!scanned) return std::nullopt;
    auto scan = std::make_shared<const RadianceScan>(std::move(*scanned));
    RowBlockSource source;
    source.width = scan->header.width;
    source.height = scan->header.height;
    source.header = {source.width, source.height, 3, "hdr"};
    const RadianceScan* s = scan.get();
    source.rows = [bytes, s](int, int y0, int count, float* rgb, RowScratch& scratch) {
        decodeRadianceRows(bytes, *s, y0, count, rgb, scratch.bytes);
    };
    source.finiteNonNegative = true;  // rgbeToFloat: a byte times a factor of 0 or 2^(e - 136)
    source.keep = std::move(scan);
    return source;
}

}  // namespace probe::detail
