// Fused Radiance decode and projection (radiance_analysis.h).
#include "radiance_analysis.h"

#include <chrono>
#include <memory>
#include <numeric>
#include <vector>

#include "image_input.h"
#include "probe/error_model.h"
#include "radiance.h"
#include "row_blocks.h"

namespace probe::detail {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Rows per block: whole chunks of the projector and whole coarse rows of the copy (factor),
// about 32 rows (a 1k-wide block of RGB floats is then 384 KiB, within a core's L2).
int blockRows(int factor) {
    const int unit = std::lcm(kProjectorChunkRows, factor);
    return unit * std::max(1, 32 / unit);
}

// Per block: its pixel counts and the CPU time of its stages.
struct BlockWork {
    PixelCounts counts;
    double decodeMs = 0.0, projectMs = 0.0, copyMs = 0.0;
};

}  // namespace

std::optional<ProbeResult> analyzeRadiance(std::span<const std::uint8_t> bytes,
                                           const ProbeOptions& options) {
    auto t0 = Clock::now();
    const std::optional<RadianceHeader> header = readRadianceHeader(bytes);
    if (!header) return std::nullopt;
    const int w = header->width, h = header->height;
    checkLimits(std::uint64_t(w), std::uint64_t(h), options.decode.limits);
    const std::optional<RadianceScan> scan = scanRadiance(bytes, *header);
    if (!scan) return std::nullopt;
    Timings timings;
    timings.decodeMs = msSince(t0);

    t0 = Clock::now();
    const LayoutChoice choice = chooseLayout(options.layout, w, h);
    const Layout layout = choice.layout;
    ProjectOptions projectOptions;
    projectOptions.order = options.order;
    Projector projector(layout, w, h, projectOptions);
    std::unique_ptr<BoxFilterStream> copy;
    int factor = 1;
    if (options.errorModel) {
        factor = referenceFactor(layout, w, h);
        copy = std::make_unique<BoxFilterStream>(layout, w, h, factor);
    }
    timings.projectMs = msSince(t0);

    t0 = Clock::now();
    const int rows = blockRows(factor);
    const int blocks = (h + rows - 1) / rows;
    std::vector<BlockWork> work(static_cast<std::size_t>(blocks));
    forEachBlock(blocks, blockThreads(options.decode.threads, blocks), [&](int b, RowScratch& s) {
        const int y0 = b * rows, n = std::min(rows, h - y0);
        BlockWork& bw = work[b];
        auto t = Clock::now();
        float* rgb = s.rows(std::size_t(w) * n * 3);
        decodeRadianceRows(bytes, *scan, y0, n, rgb, s.bytes);
        applyPixelRules(rgb, std::size_t(w) * n, false, options.decode, bw.counts);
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
        counts.negative += bw.counts.negative;
        counts.nonfinite += bw.counts.nonfinite;
        decodeCpu += bw.decodeMs, projectCpu += bw.projectMs, copyCpu += bw.copyMs;
    }
    const double cpu = decodeCpu + projectCpu + copyCpu;
    const double share = cpu > 0 ? fusedMs / cpu : 0.0;
    timings.decodeMs += decodeCpu * share;
    timings.projectMs += projectCpu * share;
    rejectNonFinite(counts, std::uint64_t(w) * std::uint64_t(h), options.decode);

    t0 = Clock::now();
    ToleranceResult level;
    level.projection = projector.finish();
    level.width = w;
    level.height = h;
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
    ProbeResult r =
        deriveFromProjection(level, choice, w, h, options, counts, timings, [&] { return errors; });
    r.timings.deriveMs += errorMs;
    return r;
}

}  // namespace probe::detail
