// Images decoded by row blocks: projected as they decode, or whole (block_analysis.h).
#include "block_analysis.h"

#include <chrono>
#include <cstring>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <vector>

#include "derived_reports.h"
#include "image_input.h"
#include "probe/elapsed.h"
#include "probe/error_model.h"
#include "reference_blocks.h"
#include "sun_pass.h"

namespace probe::detail {

void applySourceRules(const RowBlockSource& source, float* rgb, int y0, int count,
                      const DecodeOptions& options, PixelCounts& counts) {
    if (source.rules)
        source.rules(rgb, y0, count, options, counts);
    else if (!source.finiteNonNegative)
        applyPixelRules(rgb, std::size_t(source.width) * std::size_t(count), source.srgb, options,
                        counts);
}

void decodeRows(const RowBlockSource& source, int worker, int y0, int count, float* rgb,
                RowScratch& scratch, const DecodeOptions& options, PixelCounts& counts) {
    source.rows(worker, y0, count, rgb, scratch);
    applySourceRules(source, rgb, y0, count, options, counts);
}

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

void add(PixelCounts& sum, const PixelCounts& c) {
    sum.negative += c.negative;
    sum.nonfinite += c.nonfinite;
}

// The rows of a source decoded again on demand, a block at a time, with the pixel rules
// (the sun's second pass: the rows around the peak; the model choice's cut blocks).
class SourceRows final : public TexelRows {
  public:
    SourceRows(const RowBlockSource& source, int blockRows, const DecodeOptions& options)
        : source_(source), blockRows_(blockRows), options_(options) {}

    const float* row(int y) override {
        const int b = y / blockRows_;
        auto it = blocks_.find(b);
        if (it == blocks_.end()) {
            const int y0 = b * blockRows_, n = std::min(blockRows_, source_.height - y0);
            const std::size_t floats = std::size_t(source_.width) * std::size_t(n) * 3;
            PooledScratch block(floats);
            float* rgb = block->rows(floats);
            if (!scratch_) scratch_.emplace();  // the decoder's, taken when first needed
            PixelCounts ignored;                // counted in the first pass
            decodeRows(source_, 0, y0, n, rgb, **scratch_, options_, ignored);
            it = blocks_.emplace(b, std::move(block)).first;
        }
        return it->second->rows(0) +
               std::size_t(y - b * blockRows_) * std::size_t(source_.width) * 3;
    }

    // The whole image (a small one: the sun's reference when the copy is not smaller).
    Image image() {
        Image out = Image::uninitialised(source_.width, source_.height);
        for (int y = 0; y < source_.height; ++y)
            std::memcpy(out.texel(0, y), row(y), sizeof(float) * 3 * std::size_t(source_.width));
        return out;
    }

  private:
    const RowBlockSource& source_;
    int blockRows_;
    const DecodeOptions& options_;
    std::optional<PooledScratch> scratch_;
    std::map<int, PooledScratch> blocks_;
};

// The consumers of the first pass that a request asks for: the projector always, the error
// model's box-filtered copy (also the sun's reference), the sun detector's scan, the model
// choice's block sums.
struct Consumers {
    Projector projector;
    std::unique_ptr<BoxFilterStream> copy;
    int factor = 1;  // the copy's
    std::unique_ptr<LuminanceScanner> scan;
    std::unique_ptr<ReferenceBlocks> reference;
};

// The order the projection needs: model=auto answers with order 1 or 2 from the order 2
// projection (order 1's coefficients are its first four, bit for bit).
int projectedOrder(const ProbeOptions& options) { return options.autoModel ? 2 : options.order; }

// Rows per block: whole chunks of the source, of the projector, of the copy's and the
// reference's coarse rows.
int rowsPerBlock(const RowBlockSource& source, Layout layout, const ProbeOptions& options) {
    const int w = source.width, h = source.height;
    int unit = std::lcm(kProjectorChunkRows, source.chunkRows);
    if (options.errorModel || options.sun || options.autoModel)
        unit = std::lcm(unit, referenceFactor(layout, w, h));
    if (options.autoModel) unit = std::lcm(unit, referenceBlockFactor(layout, w, h));
    return blockRows(std::min(unit, h));
}

Consumers consumersFor(Layout layout, int w, int h, int rows, int workers,
                       const ProbeOptions& options) {
    ProjectOptions projectOptions = projectOptionsFor(options);
    projectOptions.order = projectedOrder(options);
    Consumers c{Projector(layout, w, h, projectOptions), nullptr, 1, nullptr, nullptr};
    if (options.errorModel || options.sun || options.autoModel) {
        c.factor = referenceFactor(layout, w, h);
        c.copy = std::make_unique<BoxFilterStream>(layout, w, h, c.factor);
    }
    if (options.sun || options.autoModel)
        c.scan = std::make_unique<LuminanceScanner>(layout, w, h, rows, workers,
                                                    std::int64_t(w) * h <= kSunPlaneTexels);
    if (options.autoModel) c.reference = std::make_unique<ReferenceBlocks>(layout, w, h, workers);
    return c;
}

// The sun report of sun=1 (or of model=auto's candidate): the detector's steps after the scan,
// on the rows read again around the peak, as the result's coefficients went.
SunReport sunOf(const Projection& projection, int order, const ProbeResult& r, Layout layout,
                const LuminanceScan& scan, const Image& coarse, SourceRows& rows, int w, int h) {
    RadianceSH paper = projection.radiance;
    paper.order = order;
    paper.L.resize(std::size_t(coefficientCount(order)));
    return sunReportOf(extractSun(rows, layout, w, h, paper, scan, coarse), r);
}

}  // namespace

ProbeResult analyzeBlocks(const RowBlockSource& source, const ProbeOptions& options,
                          Timings timings, bool faces) {
    const int w = source.width, h = source.height;
    auto t0 = Clock::now();
    const LayoutChoice choice =
        faces ? LayoutChoice{Layout::Faces, false} : chooseLayout(options.layout, w, h);
    const Layout layout = faces ? Layout::Strip : choice.layout;
    const int rows = rowsPerBlock(source, layout, options);
    const int blocks = (h + rows - 1) / rows;
    const int threads = blockThreads(options.decode.threads, blocks);
    Consumers c = consumersFor(layout, w, h, rows, threads, options);
    timings.projectMs += msSince(t0);

    // The first pass: each block decoded into a thread's cache-hot buffer and given to every
    // consumer straight away.
    t0 = Clock::now();
    if (source.start) source.start(threads);
    std::vector<BlockWork> work(static_cast<std::size_t>(blocks));
    forEachBlock(blocks, threads, [&](int b, int worker, RowScratch& s) {
        const int y0 = b * rows, n = std::min(rows, h - y0);
        BlockWork& bw = work[std::size_t(b)];
        auto t = Clock::now();
        float* rgb = s.rows(std::size_t(w) * std::size_t(n) * 3);
        decodeRows(source, worker, y0, n, rgb, s, options.decode, bw.counts);
        bw.decodeMs = msSince(t);
        t = Clock::now();
        c.projector.addBlock(y0, n, rgb);
        bw.projectMs = msSince(t);
        t = Clock::now();
        if (c.copy) c.copy->addBlock(y0, n, rgb);
        if (c.scan) c.scan->addBlock(y0, n, rgb, worker);
        if (c.reference) c.reference->addBlock(y0, n, rgb, worker);
        bw.copyMs = msSince(t);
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
    const Projection projection = c.projector.finish();
    timings.projectMs += msSince(t0);

    // After the pass: the error model from the copy, the derived forms, the sun and the model
    // choice from the rows read again where they need texels.
    t0 = Clock::now();
    Image coarse;
    IrradianceErrorReport errors;
    if (c.copy) {
        std::vector<double> weights;
        coarse = c.copy->finish(&weights);
        if (options.errorModel) {
            errors = irradianceErrorsOfCopy(coarse, weights, layout);
            errors.millis += copyCpu * share;
        }
    }
    SourceRows again(source, rereadRows(source, rows), options.decode);
    // A copy of factor 1 is the image itself (boxDownsample's, which the sun's reference uses).
    if (c.copy && c.factor == 1 && (options.sun || options.autoModel)) coarse = again.image();
    const double errorMs = msSince(t0) + copyCpu * share;
    const auto ts = Clock::now();
    if (c.scan && c.scan->needsSecondPass()) {
        // A large image: the values of the median's bucket from the rows read again.
        forEachBlock(blocks, threads, [&](int b, int worker, RowScratch& s) {
            const int y0 = b * rows, n = std::min(rows, h - y0);
            float* rgb = s.rows(std::size_t(w) * std::size_t(n) * 3);
            PixelCounts ignored;  // counted in the first pass
            decodeRows(source, worker, y0, n, rgb, s, options.decode, ignored);
            c.scan->collect(y0, n, rgb);
        });
    }
    const LuminanceScan scan = c.scan ? c.scan->finish() : LuminanceScan{};
    const double scanMs = msSince(ts);

    if (options.autoModel) {
        const IrradianceReference reference(std::move(*c.reference), again);
        ProbeResult r = chooseModelOf(
            projection, options,
            [&](const Projection& p, const ProbeOptions& o) {
                ProbeResult one = deriveFromProjection(p, choice, w, h, o, counts, timings,
                                                       [&] { return errors; });
                if (o.sun) one.sun = sunOf(p, o.order, one, layout, scan, coarse, again, w, h);
                return one;
            },
            reference);
        r.timings.deriveMs += errorMs + scanMs;
        return r;
    }
    ProbeResult r = deriveFromProjection(projection, choice, w, h, options, counts, timings,
                                         [&] { return errors; });
    if (options.sun) {
        const auto t1 = Clock::now();
        r.sun = sunOf(projection, options.order, r, layout, scan, coarse, again, w, h);
        r.timings.deriveMs += msSince(t1);
    }
    r.timings.deriveMs += errorMs + scanMs;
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
        decodeRows(source, worker, y0, n, rgb, scratch, options, counts[std::size_t(b)]);
    });
    for (const PixelCounts& c : counts) add(out.counts, c);
    rejectNonFinite(out.counts, out.image.texelCount(), options);
    return out;
}

}  // namespace probe::detail
