// Whole Radiance images by row blocks (radiance_decode.h).
#include "radiance_decode.h"

#include "image_input.h"
#include "radiance.h"
#include "row_blocks.h"

namespace probe::detail {

namespace {

constexpr int kBlockRows = 32;

}  // namespace

std::optional<Decoded> decodeRadiance(std::span<const std::uint8_t> bytes,
                                      const DecodeOptions& options) {
    const std::optional<RadianceHeader> header = readRadianceHeader(bytes);
    if (!header) return std::nullopt;
    const int w = header->width, h = header->height;
    checkLimits(std::uint64_t(w), std::uint64_t(h), options.limits);
    const std::optional<RadianceScan> scan = scanRadiance(bytes, *header);
    if (!scan) return std::nullopt;
    Decoded out;
    out.header = {w, h, 3, "hdr"};
    out.image = Image(w, h);
    const int blocks = (h + kBlockRows - 1) / kBlockRows;
    const int threads = blockThreads(options.threads, blocks);
    std::vector<PixelCounts> counts(std::size_t(blocks), PixelCounts{});
    forEachBlock(blocks, threads, [&](int b, RowScratch& scratch) {
        const int y0 = b * kBlockRows, n = std::min(kBlockRows, h - y0);
        float* rgb = out.image.texel(0, y0);
        decodeRadianceRows(bytes, *scan, y0, n, rgb, scratch.bytes);
        applyPixelRules(rgb, std::size_t(w) * n, false, options, counts[b]);
    });
    for (const PixelCounts& c : counts) {
        out.counts.negative += c.negative;
        out.counts.nonfinite += c.nonfinite;
    }
    rejectNonFinite(out.counts, out.image.texelCount(), options);
    return out;
}

}  // namespace probe::detail
