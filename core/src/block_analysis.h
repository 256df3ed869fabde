// Internal to core: an image that a reader of ours decodes by blocks of rows (Radiance,
// OpenEXR), on every core. analyzeBlocks decodes each block into a thread's cache-hot buffer
// and adds it to the projector and to the error model's copy straight away: no full float
// image. decodeBlocks decodes the whole image in place (decodeImage: previews, cube faces).
// Blocks are whole chunks of the file, of the projector and of the copy's coarse rows, so the
// sums are those of the whole-image path bit for bit, for every thread count. The pixel rules
// are decode.cpp's.
#pragma once

#include <functional>

#include "probe/decode.h"
#include "probe/probe.h"
#include "row_blocks.h"

namespace probe::detail {

struct RowBlockSource {
    int width = 0, height = 0;
    int chunkRows = 1;  // rows the file stores together: blocks are whole chunks
    // Called once, on the calling thread, with the number of workers, before any rows.
    std::function<void(int workers)> start;
    // Rows y0 .. y0 + count - 1 as linear RGB floats (3 per texel, row-major) into `rgb`,
    // on worker `worker` (0 .. workers - 1; one thread each).
    std::function<void(int worker, int y0, int count, float* rgb, RowScratch& scratch)> rows;
    // Whether every float the source writes is finite and non-negative, never -0 (Radiance's
    // RGBE: a byte times a positive power of two): the pixel rules then change and count
    // nothing, and are not run.
    bool finiteNonNegative = false;
};

// analyzeProbe of the source (not for sun=1 or layout=faces: they need the whole image).
// `timings.decodeMs` holds the time spent before (header, scan). Throws what the source throws,
// or Error as analyzeProbe.
ProbeResult analyzeBlocks(const RowBlockSource& source, const ProbeOptions& options,
                          Timings timings);

// The whole image, with the pixel rules applied and counted; `header` is returned as given.
// Throws what the source throws, or Error (Unusable: non-finite pixels).
Decoded decodeBlocks(const RowBlockSource& source, const DecodeOptions& options,
                     const ImageHeader& header);

}  // namespace probe::detail
