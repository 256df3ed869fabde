// The sun detector's scan of every texel, fed by row blocks (sun_pass.h).
#include <algorithm>
#include <bit>
#include <cstring>
#include <vector>

#include "probe/layout.h"
#include "row_blocks.h"
#include "sun_pass.h"

namespace probe::detail {

namespace {

// Buckets by the top 14 bits of a float's order key (sign, exponent, 5 bits of mantissa: a
// bucket spans 1/32 of an octave): 64 KiB of counts per worker, within a core's L2.
constexpr int kBucketBits = 14;

// The float's bits turned so that unsigned order is the order of the values.
std::uint32_t orderKey(float f) {
    const std::uint32_t u = std::bit_cast<std::uint32_t>(f);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

}  // namespace

struct LuminanceScanner::State {
    Layout layout;
    int width, height, blockRows;
    int faceSize = 0;                // cross: texels see a direction by their face cell
    std::vector<std::uint8_t> cells;  // cross: whether each face cell sees a direction
    int cellsAcross = 0;
    PooledScratch plane;  // block b's luminances from b * blockRows * width
    std::vector<std::int64_t> counts;  // per block
    struct Peak {
        std::int64_t index = -1;
        double luminance = 0.0;
    };
    std::vector<Peak> peaks;  // per block
    std::vector<std::vector<std::uint32_t>> histograms;  // per worker

    bool sees(int x, int y) const {
        switch (layout) {
            case Layout::Angular:
            case Layout::MirrorBall:
                return insideDisc(width, x, y);
            case Layout::Cross:
                return cells[std::size_t(y / faceSize) * cellsAcross + x / faceSize] != 0;
            default:
                return true;
        }
    }
};

LuminanceScanner::LuminanceScanner(Layout layout, int width, int height, int blockRows,
                                   int workers)
    : state_(std::make_unique<State>()) {
    State& s = *state_;
    s.layout = layout == Layout::Faces ? Layout::Strip : layout;
    s.width = width;
    s.height = height;
    s.blockRows = blockRows;
    if (s.layout == Layout::Cross) {
        // A face cell sees directions everywhere or nowhere: its centre texel tells which.
        s.faceSize = cubeFaceSize(s.layout, width, height);
        s.cellsAcross = width / s.faceSize;
        const int down = height / s.faceSize;
        s.cells.resize(std::size_t(s.cellsAcross) * down);
        for (int cy = 0; cy < down; ++cy)
            for (int cx = 0; cx < s.cellsAcross; ++cx)
                s.cells[std::size_t(cy) * s.cellsAcross + cx] =
                    texelGeometry(s.layout, width, height, cx * s.faceSize + s.faceSize / 2,
                                  cy * s.faceSize + s.faceSize / 2)
                        .solidAngle > 0;
    }
    s.plane->rows(std::size_t(width) * std::size_t(height));  // written before read
    const int blocks = (height + blockRows - 1) / blockRows;
    s.counts.assign(std::size_t(blocks), 0);
    s.peaks.assign(std::size_t(blocks), {});
    s.histograms.resize(std::size_t(std::max(workers, 1)));
}

LuminanceScanner::~LuminanceScanner() = default;

void LuminanceScanner::addBlock(int y0, int count, const float* rgb, int worker) {
    State& s = *state_;
    const std::size_t block = std::size_t(y0 / s.blockRows);
    std::vector<std::uint32_t>& histogram = s.histograms[std::size_t(worker)];
    if (histogram.empty()) histogram.assign(std::size_t(1) << kBucketBits, 0);
    float* out = s.plane->rows(0) + std::size_t(y0) * std::size_t(s.width);
    std::int64_t n = 0;
    State::Peak peak;
    for (int y = y0; y < y0 + count; ++y) {
        const float* row = rgb + std::size_t(y - y0) * std::size_t(s.width) * 3;
        for (int x = 0; x < s.width; ++x) {
            if (!s.sees(x, y)) continue;
            const double l = texelLuminance(row + 3 * std::size_t(x));
            const float f = float(l);
            out[n++] = f;
            ++histogram[orderKey(f) >> (32 - kBucketBits)];
            if (peak.index < 0 || l > peak.luminance)
                peak = {std::int64_t(y) * s.width + x, l};
        }
    }
    s.counts[block] = n;
    s.peaks[block] = peak;
}

LuminanceScan LuminanceScanner::finish() {
    State& s = *state_;
    LuminanceScan out;
    std::int64_t n = 0;
    for (std::size_t b = 0; b < s.peaks.size(); ++b) {
        const State::Peak& p = s.peaks[b];
        if (p.index >= 0 && (out.peak < 0 || p.luminance > out.peakLuminance))
            out.peak = p.index, out.peakLuminance = p.luminance;
        n += s.counts[b];
    }
    if (n == 0) return out;
    // The element of rank n / 2: its bucket from the histograms, then its rank among the
    // bucket's values (the same value std::nth_element finds over all of them).
    std::vector<std::uint64_t> buckets(std::size_t(1) << kBucketBits, 0);
    for (const std::vector<std::uint32_t>& h : s.histograms)
        for (std::size_t i = 0; i < h.size(); ++i) buckets[i] += h[i];
    const std::uint64_t rank = std::uint64_t(n) / 2;
    std::uint64_t below = 0;
    std::size_t bucket = 0;
    while (below + buckets[bucket] <= rank) below += buckets[bucket++];
    std::vector<float> inBucket;
    inBucket.reserve(std::size_t(buckets[bucket]));
    for (std::size_t b = 0; b < s.counts.size(); ++b) {
        const float* values = s.plane->rows(0) + b * std::size_t(s.blockRows) * std::size_t(s.width);
        for (std::int64_t i = 0; i < s.counts[b]; ++i)
            if ((orderKey(values[i]) >> (32 - kBucketBits)) == bucket) inBucket.push_back(values[i]);
    }
    const auto mid = inBucket.begin() + std::ptrdiff_t(rank - below);
    std::nth_element(inBucket.begin(), mid, inBucket.end());
    out.medianLuminance = *mid;
    return out;
}

}  // namespace probe::detail
