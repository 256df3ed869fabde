// Eq. 1-2: L_lm = sum_texels L(texel) Y_lm(dir) dOmega, over fixed chunks of 8 rows combined
// in chunk order. The scheme (tables, local bases, float lanes) is described in projection.h;
// the rows are summed by chunk_sums.cpp.
#include <algorithm>
#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "chunk_sums.h"
#include "probe/error.h"
#include "probe/projection.h"
#include "probe/sh.h"
#include "projection_tables.h"
#include "row_blocks.h"
#include "table_cache.h"

namespace probe {

using namespace detail;

struct Projector::State {
    State(Layout layout, int width, int height, const ProjectOptions& options)
        : rows(layout, width, height, options) {}
    RowProjector rows;
    std::vector<ChunkSums> chunks;
    int next = 0;                 // addRows: the next row
    std::atomic<int> blocked{0};  // addBlock: rows added
};

namespace {

// The chunks' sums added in chunk order: the same whatever the thread count.
ChunkSums combineChunks(const std::vector<ChunkSums>& chunks, std::size_t setFloats,
                        bool perTexel) {
    ChunkSums total;
    total.L.assign(setFloats, 0.0);
    for (const ChunkSums& c : chunks) {
        if (c.L.empty()) continue;
        for (std::size_t i = 0; i < setFloats; ++i) total.L[i] += c.L[i];
        for (int ch = 0; ch < 3; ++ch) {
            total.min[ch] = std::min(total.min[ch], c.min[ch]);
            total.max[ch] = std::max(total.max[ch], c.max[ch]);
            total.weighted[ch] += c.weighted[ch];
        }
        total.solidAngle += c.solidAngle;
        total.texels += c.texels;
        if (perTexel ? c.peakLuminance > total.peakLuminance : c.peakFloat > total.peakFloat) {
            total.peakLuminance = c.peakLuminance;
            total.peakFloat = c.peakFloat;
            total.peakX = c.peakX;
            total.peakY = c.peakY;
        }
    }
    return total;
}

}  // namespace

Projector::Projector(Layout layout, int width, int height, const ProjectOptions& options) {
    if (options.order < 0 || options.order > kMaxOrder)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "order must be 0.." + std::to_string(kMaxOrder));
    (void)chooseLayout(layout, width, height);  // shape check
    state_ = std::make_unique<State>(layout, width, height, options);
    state_->chunks.resize((height + kRowsPerChunk - 1) / kRowsPerChunk);
}

Projector::~Projector() = default;
Projector::Projector(Projector&&) noexcept = default;
Projector& Projector::operator=(Projector&&) noexcept = default;

int Projector::nextRow() const { return state_->next; }

void Projector::addRows(int y0, int count, const float* rgb) {
    State& s = *state_;
    const RowProjector& rows = s.rows;
    if (y0 != s.next || count < 0 || y0 + count > rows.h)
        throw Error(ErrorKind::Internal, "internal",
                    "projector rows out of order: got " + std::to_string(y0) + ", expected " +
                        std::to_string(s.next));
    if (count == 0) return;
    const int cFirst = y0 / kRowsPerChunk, cLast = (y0 + count - 1) / kRowsPerChunk;
    const int n = cLast - cFirst + 1;
    const std::size_t rowFloats = std::size_t(3) * rows.w;
    const std::size_t setFloats = std::size_t(rows.sets) * rows.K * 3;
    std::atomic<int> next{0};
    auto worker = [&] {
        for (int i = next++; i < n; i = next++) {
            const int c = cFirst + i;
            ChunkSums& sums = s.chunks[c];
            if (sums.L.empty()) sums.L.assign(setFloats, 0.0);
            const int r0 = std::max(y0, c * kRowsPerChunk);
            const int r1 = std::min(y0 + count, (c + 1) * kRowsPerChunk);
            for (int y = r0; y < r1; ++y)
                rows.processRow(y, rgb + std::size_t(y - y0) * rowFloats, sums);
        }
    };
    int threads = rows.options.threads;
    if (threads <= 0) {
        // One thread per hardware thread, but not for less work than a thread's start costs
        // (~0.1 ms; several ms where the other cores are busy): a small probe stays on the
        // calling thread. The chunks, and so the result, are the same either way.
        constexpr std::size_t kTexelsPerThread = std::size_t(1) << 17;
        const std::size_t texels = std::size_t(count) * std::size_t(rows.w);
        threads = detail::hardwareThreads();
        threads = int(std::min<std::size_t>(std::size_t(threads),
                                            std::max<std::size_t>(1, texels / kTexelsPerThread)));
    }
    threads = std::min(threads, n);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    s.next = y0 + count;
}

void Projector::addBlock(int y0, int count, const float* rgb) {
    State& s = *state_;
    const RowProjector& rows = s.rows;
    if (y0 < 0 || count <= 0 || y0 + count > rows.h || y0 % kRowsPerChunk != 0 ||
        (count % kRowsPerChunk != 0 && y0 + count != rows.h))
        throw Error(ErrorKind::Internal, "internal",
                    "projector block not on chunks: rows " + std::to_string(y0) + " + " +
                        std::to_string(count));
    const std::size_t rowFloats = std::size_t(3) * rows.w;
    const std::size_t setFloats = std::size_t(rows.sets) * rows.K * 3;
    for (int c = y0 / kRowsPerChunk; c * kRowsPerChunk < y0 + count; ++c) {
        ChunkSums& sums = s.chunks[c];
        sums.L.assign(setFloats, 0.0);
        const int r1 = std::min(y0 + count, (c + 1) * kRowsPerChunk);
        for (int y = c * kRowsPerChunk; y < r1; ++y)
            rows.processRow(y, rgb + std::size_t(y - y0) * rowFloats, sums);
    }
    s.blocked += count;
}

Projection Projector::finish() {
    State& s = *state_;
    const RowProjector& rows = s.rows;
    const int added = std::max(s.next, s.blocked.load());
    if (added != rows.h)
        throw Error(ErrorKind::Internal, "internal",
                    "projector finished after " + std::to_string(added) + " of " +
                        std::to_string(rows.h) + " rows");
    const int K = rows.K;
    const ChunkSums total =
        combineChunks(s.chunks, std::size_t(rows.sets) * K * 3, rows.perTexel());
    const std::vector<double> paper = toPaperBasis(total.L, rows.options.order, rows.basisGroups());

    double solidAngleSum = 0.0;
    std::size_t texels = 0;
    if (rows.perTexel()) {
        solidAngleSum = total.solidAngle;
        texels = total.texels;
    } else if (rows.layout == Layout::Equirect) {
        solidAngleSum = rows.equirect->solidAngleSum;
        texels = rows.equirect->texels;
    } else if (!rows.isCube()) {
        solidAngleSum = rows.quadrant->solidAngleSum;
        texels = rows.quadrant->texels;
    } else {
        solidAngleSum = 6.0 * rows.quadrant->solidAngleSum;
        texels = 6 * rows.quadrant->texels;
    }

    Projection out{RadianceSH(rows.options.order), {}};
    for (int k = 0; k < K; ++k)
        out.radiance.L[k] = {paper[k * 3], paper[k * 3 + 1], paper[k * 3 + 2]};
    ProjectionStats& st = out.stats;
    st.solidAngleSum = solidAngleSum;
    st.texels = texels;
    if (texels > 0 && total.peakX >= 0) {
        st.min = {total.min[0], total.min[1], total.min[2]};
        st.max = {total.max[0], total.max[1], total.max[2]};
        if (rows.perTexel()) {
            const double inv = 1.0 / total.solidAngle;
            st.mean = {total.weighted[0] * inv, total.weighted[1] * inv, total.weighted[2] * inv};
        } else {
            // sum L omega = L00 / Y00.
            st.mean = out.radiance.L[0] / (shNormalization(0, 0) * solidAngleSum);
        }
        st.peakLuminance = total.peakLuminance;
        st.peakDirection =
            texelGeometry(rows.layout, rows.w, rows.h, total.peakX, total.peakY).direction;
    }
    return out;
}

Projection project(const Image& image, Layout layout, const ProjectOptions& options) {
    Projector p(layout, image.width, image.height, options);
    p.addRows(0, image.height, image.rgb.data());
    return p.finish();
}

Projection project(const Image& image, Layout layout, int order, int threads) {
    ProjectOptions options;
    options.order = order;
    options.threads = threads;
    return project(image, layout, options);
}

void clearProjectionCache() { clearTables(); }

}  // namespace probe
