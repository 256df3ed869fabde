// OpenEXR files by row blocks (openexr_blocks.h).
#include "openexr_blocks.h"

#include <chrono>
#include <memory>
#include <vector>

#include "block_analysis.h"
#include "image_input.h"
#include "openexr.h"
#include "probe/elapsed.h"

namespace probe::detail {

namespace {

// The source of a scanned file: one reader per worker, opened on the worker's first block.
struct OpenExrSource {
    std::span<const std::uint8_t> bytes;
    OpenExrScan scan;
    std::vector<std::unique_ptr<OpenExrRows>> readers;

    RowBlockSource rowBlocks() {
        RowBlockSource s;
        s.width = scan.width;
        s.height = scan.height;
        s.chunkRows = scan.chunkRows;
        s.start = [this](int workers) { readers.resize(std::size_t(workers)); };
        s.rows = [this](int worker, int y0, int count, float* rgb, RowScratch&) {
            std::unique_ptr<OpenExrRows>& reader = readers[std::size_t(worker)];
            if (!reader) reader = std::make_unique<OpenExrRows>(bytes);
            reader->read(y0, count, rgb);
        };
        return s;
    }
};

// The scan of a file openexr.h takes, once its size is within the limits.
std::optional<OpenExrScan> scanWithin(std::span<const std::uint8_t> bytes,
                                      const DecodeLimits& limits) {
    const std::optional<OpenExrScan> scan = scanOpenExr(bytes);
    if (scan) checkLimits(std::uint64_t(scan->width), std::uint64_t(scan->height), limits);
    return scan;
}

}  // namespace

std::optional<ProbeResult> analyzeOpenExr(std::span<const std::uint8_t> bytes,
                                          const ProbeOptions& options, Timings timings) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::optional<OpenExrScan> scan = scanWithin(bytes, options.decode.limits);
    if (!scan) return std::nullopt;
    timings.decodeMs += msSince(t0);
    OpenExrSource source{bytes, *scan, {}};
    try {
        return analyzeBlocks(source.rowBlocks(), options, timings);
    } catch (const OpenExrFailure&) {
        return std::nullopt;
    }
}

std::optional<Decoded> decodeOpenExr(std::span<const std::uint8_t> bytes,
                                     const DecodeOptions& options) {
    const std::optional<OpenExrScan> scan = scanWithin(bytes, options.limits);
    if (!scan) return std::nullopt;
    OpenExrSource source{bytes, *scan, {}};
    try {
        return decodeBlocks(source.rowBlocks(), options,
                            {scan->width, scan->height, scan->channels, "openexr"});
    } catch (const OpenExrFailure&) {
        return std::nullopt;
    }
}

}  // namespace probe::detail
