// Internal to core: the one driver of every analysis. A probe is a row-block source (every
// reader: image_sources.h); analyzeBlocks decodes each block into a thread's cache-hot buffer
// and gives it at once to the consumers the request asks for: the projector (always), the
// error model's box-filtered copy, the sun detector's scan, the model choice's block sums. No
// full float image: the steps after the pass that need texels (the sun's region, the model
// choice's cut blocks) read those rows again from the source. decodeBlocks decodes the whole
// image (decodeImage: previews). Blocks are whole chunks of the file, of the projector and of
// the coarse rows, so the sums are the same bits for every thread count. The pixel rules are
// decode.cpp's.
#pragma once

#include <algorithm>
#include <functional>
#include <memory>

#include "probe/decode.h"
#include "probe/probe.h"
#include "row_blocks.h"

namespace probe::detail {

struct RowBlockSource {
    int width = 0, height = 0;
    int chunkRows = 1;  // rows the file stores together: blocks are whole chunks
    // Whether a block read again after the pass opens the file again (OpenImageIO's reader):
    // then rows are read again in the pass's blocks; else in blocks of about 8 rows
    // (rereadRows), so that the sun's region decodes few rows again.
    bool rereadReopens = false;
    // Called once, on the calling thread, with the number of workers, before any rows.
    std::function<void(int workers)> start;
    // Rows y0 .. y0 + count - 1 as linear RGB floats (3 per texel, row-major) into `rgb`,
    // on worker `worker` (0 .. workers - 1; one thread each). Rows may be asked for again
    // after the first pass (the sun's second pass), on worker 0.
    std::function<void(int worker, int y0, int count, float* rgb, RowScratch& scratch)> rows;
    // The pixel rules (decode.cpp) on a block the source wrote, rows y0 .. y0 + count - 1;
    // empty: applyPixelRules with `srgb` on every texel, unless finiteNonNegative.
    std::function<void(float* rgb, int y0, int count, const DecodeOptions& options,
                       PixelCounts& counts)>
        rules;
    bool srgb = false;  // 8- and 16-bit integer pixels, sRGB-encoded (OpenImageIO's readers)
    // Whether every float the source writes is finite and non-negative, never -0 (Radiance's
    // RGBE: a byte times a positive power of two): the pixel rules then change and count
    // nothing, and are not run. Also set for an image already decoded (analyzeImage), whose
    // texels are taken as they are.
    bool finiteNonNegative = false;
    ImageHeader header;                // what decodeImage reports
    std::shared_ptr<const void> keep;  // the readers' state, alive as long as the source
};

// The rows of a block read again after a pass of `passRows`-row blocks: whole chunks, about 8
// rows where the source goes straight to any chunk.
inline int rereadRows(const RowBlockSource& source, int passRows) {
    if (source.rereadReopens) return passRows;
    return source.chunkRows * std::max(1, 8 / source.chunkRows);
}

// The pixel rules of the source on a block it wrote (its own, or applyPixelRules).
void applySourceRules(const RowBlockSource& source, float* rgb, int y0, int count,
                      const DecodeOptions& options, PixelCounts& counts);
// Rows y0 .. y0 + count - 1 of the source on `worker`, with its pixel rules counted in `counts`.
void decodeRows(const RowBlockSource& source, int worker, int y0, int count, float* rgb,
                RowScratch& scratch, const DecodeOptions& options, PixelCounts& counts);

// analyzeProbe of the source, every option; `faces`: the source is six faces' strip (layout
// faces). `timings.decodeMs` holds the time spent before (header, scan). Throws what the
// source throws, or Error as analyzeProbe.
ProbeResult analyzeBlocks(const RowBlockSource& source, const ProbeOptions& options,
                          Timings timings, bool faces = false);

// The whole image, with the pixel rules applied and counted; `header` is returned as given.
// Throws what the source throws, or Error (Unusable: non-finite pixels).
Decoded decodeBlocks(const RowBlockSource& source, const DecodeOptions& options,
                     const ImageHeader& header);

}  // namespace probe::detail
