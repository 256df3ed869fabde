// OpenEXR files by row blocks (openexr_blocks.h).
#include "openexr_blocks.h"

#include <memory>
#include <vector>

#include "image_input.h"
#include "openexr.h"

namespace probe::detail {

namespace {

// One reader per worker, opened on the worker's first block.
struct OpenExrReaders {
    std::span<const std::uint8_t> bytes;
    std::vector<std::unique_ptr<OpenExrRows>> readers;
};

}  // namespace

std::optional<RowBlockSource> openExrSource(std::span<const std::uint8_t> bytes,
                                            const DecodeLimits& limits) {
    const std::optional<OpenExrScan> scan = scanOpenExr(bytes);
    if (!scan) return std::nullopt;
    checkLimits(std::uint64_t(scan->width), std::uint64_t(scan->height), limits);
    auto state = std::make_shared<OpenExrReaders>(OpenExrReaders{bytes, {}});
    RowBlockSource s;
    s.width = scan->width;
    s.height = scan->height;
    s.chunkRows = scan->chunkRows;
    s.header = {scan->width, scan->height, scan->channels, "openexr"};
    OpenExrReaders* r = state.get();
    s.start = [r](int workers) { r->readers.resize(std::size_t(workers)); };
    s.rows = [r](int worker, int y0, int count, float* rgb, RowScratch&) {
        std::unique_ptr<OpenExrRows>& reader = r->readers[std::size_t(worker)];
        if (!reader) reader = std::make_unique<OpenExrRows>(r->bytes);
        reader->read(y0, count, rgb);
    };
    s.keep = std::move(state);
    return s;
}

}  // namespace probe::detail
