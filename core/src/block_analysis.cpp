// Images decoded by row blocks: projected as they decode, or whole (block_analysis.h).
#include "block_analysis.h"

#include <chrono>
#include <memory>
#include <numeric>
#include <vector>

#include "image_input.h"
#include "probe/error_model.h"
#include "probe/elapsed.h"

namespace probe::detail {

namespace {

using Clock = std::chrono::steady_clock;

// Rows per block: whole units (`unit` rows), about 32 rows (a 1k-wide block of RGB floats is
// then 384 KiB, within a core's L2), more when one unit is longer.
int blockRows(int unit) { return unit * std::max(1, 32 / unit); }

// Per block: its pixel counts and the CPU time of its stages.
struct BlockWork {
    PixelCounts counts;
    double decodeMs = 0.0, projectMs = 0.0, copyMs = 0.0;
};

// decode.cpp's pixel rules on a block of the source's linear floats, unless the source never
// writes a float they would change or count.
void applySourceRules(const RowBlockSource& source, float* rgb, std::size_t texels,
                      const DecodeOptions& options, PixelCounts& counts) {
    if (!source.finiteNonNegative) applyPixelRules(rgb, texels, false, options, counts);
}

void add(PixelCounts& sum, const PixelCounts& c) {
    sum.negative += c.negative;
    sum.nonfinite += c.nonfinite;
}

}  // namespace

ProbeResult analyzeBlocks(const RowBlockSource& source, const ProbeOptions& options,
                          Timings timings) {
    const int w = source.width, h = source.height;
    auto t0 = Clock::now();
    const LayoutChoice choice = chooseLayout(options.layout, w, h);
    const Layout layout = choice.layout;
    const ProjectOptions projectOptions = projectOptionsFor(options);
    Projector projector(layout, w, h, projectOptions);
    std::unique_ptr<BoxFilterStream> copy;
    int factor = 1;
    if (options.errorModel) {
        factor = referenceFactor(layout, w, h);
        copy = std::make_unique<BoxFilterStream>(layout, w, h, factor);
    }
    timings.projectMs += msSince(t0);

    // Blocks of whole chunks of the file, of the projector and of the copy's coarse rows.
    t0 = Clock::now();
    const int rows = blockRows(std::lcm(std::lcm(kProjectorChunkRows, factor), source.chunkRows));
    const int blocks = (h + rows - 1) / rows;
    const int threads = blockThreads(options.decode.threads, blocks);
    if (source.start) source.start(threads);
    std::vector<BlockWork> work(static_cast<std::size_t>(blocks));
    forEachBlock(blocks, threads, [&](int b, int worker, RowScratch& s) {
        const int y0 = b * rows, n = std::min(rows, h - y0);
        BlockWork& bw = work[std::size_t(b)];
        auto t = Clock::now();
        float* rgb = s.rows(std::size_t(w) * std::size_t(n) * 3);
        source.rows(worker, y0, n, rgb, s);
        applySourceRules(source, rgb, std::size_t(w) * std::size_t(n), options.decode, bw.counts);
        bw.decodeMs = msSince(t);
        t = Clock::now();
        projector.addBlock(y0, n, rgb);
        bw.projectMs = msSince(t);
        if (copy) {
            t = Clock::now();
            copy->addBlock(y0, n, rgb);
            bw.copyMs = msSince(t);
        }
    });
    const double fusedMs = msSince(t0);

    // The fused wall time shared out by the stages' CPU time.
    PixelCounts counts;
    double decodeCpu = 0.0, projectCpu = 0.0, copyCpu = 0.0;
    for (const BlockWork& bw : work) {
        add(counts, bw.counts);
        decodeCpu += bw.decodeMs, projectCpu += bw.projectMs, copyCpu += bw.copyMs;
    }
    const double cpu = decodeCpu + projectCpu + copyCpu;
    const double share = cpu > 0 ? fusedMs / cpu : 0.0;
    timings.decodeMs += decodeCpu * share;
    timings.projectMs += projectCpu * share;
    rejectNonFinite(counts, std::uint64_t(w) * std::uint64_t(h), options.decode);

    t0 = Clock::now();
    const Projection projection = projector.finish();
    timings.projectMs += msSince(t0);

    t0 = Clock::now();
    IrradianceErrorReport errors;
    if (copy) {
        std::vector<double> weights;
        const Image small = copy->finish(&weights);
        errors = irradianceErrorsOfCopy(small, weights, layout);
        errors.millis += copyCpu * share;
    }
    const double errorMs = msSince(t0) + copyCpu * share;
    ProbeResult r = deriveFromProjection(projection, choice, w, h, options, counts, timings,
                                         [&] { return errors; });
    r.timings.deriveMs += errorMs;
    return r;
}

Decoded decodeBlocks(const RowBlockSource& source, const DecodeOptions& options,
                     const ImageHeader& header) {
    const int w = source.width, h = source.height;
    Decoded out;
    out.header = header;
    out.image = Image::uninitialised(w, h);  // every row is decoded into
    const int rows = blockRows(source.chunkRows);
    const int blocks = (h + rows - 1) / rows;
    const int threads = blockThreads(options.threads, blocks);
    if (source.start) source.start(threads);
    std::vector<PixelCounts> counts(std::size_t(blocks), PixelCounts{});
    forEachBlock(blocks, threads, [&](int b, int worker, RowScratch& scratch) {
        const int y0 = b * rows, n = std::min(rows, h - y0);
        float* rgb = out.image.texel(0, y0);
        source.rows(worker, y0, n, rgb, scratch);
        applySourceRules(source, rgb, std::size_t(w) * std::size_t(n), options,
                         counts[std::size_t(b)]);
    });
    for (const PixelCounts& c : counts) add(out.counts, c);
    rejectNonFinite(out.counts, out.image.texelCount(), options);
    return out;
}

}  // namespace probe::detail
