// The sun detector's scan of every texel, fed by row blocks (sun_pass.h).
#include <algorithm>
#include <bit>
#include <cstring>
#include <optional>
#include <vector>

#include "avx2.h"
#include "probe/layout.h"
#include "row_blocks.h"
#include "sun_pass.h"

#ifdef PROBE_HAVE_AVX2_KERNEL
#include <immintrin.h>
#endif

namespace probe::detail {

namespace {

// Buckets by the top 14 bits of a float's order key (sign, exponent, 5 bits of mantissa: a
// bucket spans 1/32 of an octave).
constexpr int kBucketBits = 14;
// Each bucket counted in 2 lanes by column, so that neighbouring texels of one bucket (a sky)
// do not wait on each other's increments.
constexpr int kLaneBits = 1, kLanes = 1 << kLaneBits;

// The float's bits turned so that unsigned order is the order of the values: negative values
// all bits flipped, others the sign bit set (without a branch, so that loops over it vectorise).
std::uint32_t orderKey(float f) {
    const std::uint32_t u = std::bit_cast<std::uint32_t>(f);
    const std::uint32_t negative = std::uint32_t(std::int32_t(u) >> 31);
    return u ^ (negative | 0x80000000u);
}

std::uint32_t bucketOf(float f) { return orderKey(f) >> (32 - kBucketBits); }

// The values of `bucket` among values[0, n), appended to `out` (the bucket holds few of them).
void appendBucketValuesBaseline(const float* values, std::size_t n, std::uint32_t bucket,
                                std::vector<float>& out) {
    for (std::size_t i = 0; i < n; ++i)
        if (bucketOf(values[i]) == bucket) out.push_back(values[i]);
}

#ifdef PROBE_HAVE_AVX2_KERNEL
// The same, eight values' buckets computed and compared at once (orderKey in integer lanes);
// only a group holding one of the bucket's values is looked at value by value.
__attribute__((target("avx2"))) void appendBucketValuesAvx2(const float* values, std::size_t n,
                                                            std::uint32_t bucket,
                                                            std::vector<float>& out) {
    const __m256i sign = _mm256_set1_epi32(std::int32_t(0x80000000u));
    const __m256i wanted = _mm256_set1_epi32(std::int32_t(bucket));
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256i u = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(values + i));
        const __m256i key = _mm256_xor_si256(u, _mm256_or_si256(_mm256_srai_epi32(u, 31), sign));
        const __m256i hit = _mm256_cmpeq_epi32(_mm256_srli_epi32(key, 32 - kBucketBits), wanted);
        if (_mm256_movemask_ps(_mm256_castsi256_ps(hit)) == 0) continue;
        for (std::size_t j = i; j < i + 8; ++j)
            if (bucketOf(values[j]) == bucket) out.push_back(values[j]);
    }
    appendBucketValuesBaseline(values + i, n - i, bucket, out);
}
#endif

void appendBucketValues(const float* values, std::size_t n, std::uint32_t bucket,
                        std::vector<float>& out) {
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (useAvx2()) return appendBucketValuesAvx2(values, n, bucket, out);
#endif
    appendBucketValuesBaseline(values, n, bucket, out);
}

// The luminances of `count` texels (count >= 1) as floats into `values`, and the largest of
// them in double: the one a scan that keeps the first strictly larger value finds, up to the
// sign of a zero (the peak's own luminance is read again where it is found).
inline __attribute__((always_inline)) double runLuminancesBody(const float* rgb, std::size_t count,
                                                               float* values) {
    double largest = texelLuminance(rgb);
    for (std::size_t i = 0; i < count; ++i) {
        const double l = texelLuminance(rgb + 3 * i);
        values[i] = float(l);
        largest = l > largest ? l : largest;
    }
    return largest;
}

#ifdef PROBE_HAVE_AVX2_KERNEL
// Four texels at a time: their RGB floats split into channels, the luminance of each in a
// double lane (multiplies and adds in texelLuminance's order, no FMA), rounded to float; the
// lanes' largest as the scan's comparison keeps it (maxpd(l, m) is l > m ? l : m).
__attribute__((target("avx2"))) double runLuminancesAvx2(const float* rgb, std::size_t count,
                                                         float* values) {
    const double first = texelLuminance(rgb);
    __m256d largest4 = _mm256_set1_pd(first);
    const __m256d kr = _mm256_set1_pd(0.2126), kg = _mm256_set1_pd(0.7152),
                  kb = _mm256_set1_pd(0.0722);
    std::size_t i = 0;
    for (; i + 4 <= count; i += 4) {
        const float* p = rgb + 3 * i;
        const __m128 a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + 4), c = _mm_loadu_ps(p + 8);
        // a = r0 g0 b0 r1, b = g1 b1 r2 g2, c = b2 r3 g3 b3
        const __m128 u = _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 0, 3, 2));  // r2 g2 b2 r3
        const __m128 r = _mm_shuffle_ps(a, u, _MM_SHUFFLE(3, 0, 3, 0));
        const __m128 g =
            _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)),
                           _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
        const __m128 bl =
            _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)),
                           _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)), _MM_SHUFFLE(2, 0, 2, 0));
        const __m256d l = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(kr, _mm256_cvtps_pd(r)),
                                                      _mm256_mul_pd(kg, _mm256_cvtps_pd(g))),
                                        _mm256_mul_pd(kb, _mm256_cvtps_pd(bl)));
        _mm_storeu_ps(values + i, _mm256_cvtpd_ps(l));
        largest4 = _mm256_max_pd(l, largest4);
    }
    alignas(32) double lanes[4];
    _mm256_store_pd(lanes, largest4);
    double largest = first;
    for (double v : lanes) largest = v > largest ? v : largest;
    for (; i < count; ++i) {
        const double l = texelLuminance(rgb + 3 * i);
        values[i] = float(l);
        largest = l > largest ? l : largest;
    }
    return largest;
}
#endif

double runLuminances(const float* rgb, std::size_t count, float* values) {
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (useAvx2()) return runLuminancesAvx2(rgb, count, values);
#endif
    return runLuminancesBody(rgb, count, values);
}

}  // namespace

struct LuminanceScanner::State {
    Layout layout;
    int width, height, blockRows;
    int faceSize = 0;                 // cross: texels see a direction by their face cell
    std::vector<std::uint8_t> cells;  // cross: whether each face cell sees a direction
    int cellsAcross = 0;
    // The luminances kept, block b's from b * blockRows * width (null: not kept, a second pass
    // brings the bucket's), in a buffer of the scratch pool.
    std::optional<PooledScratch> planeBuffer;
    float* plane = nullptr;
    std::vector<std::vector<float>> bucketValues;  // the second pass's, per block
    std::vector<std::int64_t> counts;              // per block
    struct Peak {
        std::int64_t index = -1;
        double luminance = 0.0;
    };
    std::vector<Peak> peaks;                // per block
    std::vector<PooledScratch> histograms;  // per worker: its `counts`
    // The median's bucket and the count of values in the buckets below it (selectBucket).
    std::int64_t n = -1;
    std::size_t bucket = 0;
    std::uint64_t below = 0;

    void selectBucket() {
        if (n >= 0) return;
        n = 0;
        for (std::int64_t c : counts) n += c;
        if (n == 0) return;
        std::vector<std::uint64_t> buckets(std::size_t(1) << kBucketBits, 0);
        for (PooledScratch& h : histograms)
            for (std::size_t i = 0; i < h->counts.size(); ++i)
                buckets[i >> kLaneBits] += h->counts[i];
        const std::uint64_t rank = std::uint64_t(n) / 2;
        while (below + buckets[bucket] <= rank) below += buckets[bucket++];
    }

    // The texels of row y that see a direction: runs [begin, end) of columns, in order.
    void seeingRuns(int y, std::vector<std::pair<int, int>>& runs) const {
        runs.clear();
        switch (layout) {
            case Layout::Angular:
            case Layout::MirrorBall: {
                int x = 0;
                while (x < width && !insideDisc(width, x, y)) ++x;
                int end = x;
                while (end < width && insideDisc(width, end, y)) ++end;
                if (end > x) runs.push_back({x, end});
                return;
            }
            case Layout::Cross:
                for (int cx = 0; cx < cellsAcross; ++cx)
                    if (cells[std::size_t(y / faceSize) * cellsAcross + cx])
                        runs.push_back({cx * faceSize, (cx + 1) * faceSize});
                return;
            default:
                runs.push_back({0, width});
        }
    }
};

LuminanceScanner::LuminanceScanner(Layout layout, int width, int height, int blockRows, int workers,
                                   bool keepValues)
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
    if (keepValues) {
        const std::size_t texels = std::size_t(width) * std::size_t(height);
        s.planeBuffer.emplace(texels);
        s.plane = (*s.planeBuffer)->rows(texels);  // written before read
    }
    const int blocks = (height + blockRows - 1) / blockRows;
    s.counts.assign(std::size_t(blocks), 0);
    s.peaks.assign(std::size_t(blocks), {});
    s.histograms.resize(std::size_t(std::max(workers, 1)));
    for (PooledScratch& h : s.histograms) h->counts.clear();  // filled on the worker's first block
}

LuminanceScanner::~LuminanceScanner() = default;

void LuminanceScanner::addBlock(int y0, int count, const float* rgb, int worker) {
    State& s = *state_;
    const std::size_t block = std::size_t(y0 / s.blockRows);
    std::vector<std::uint32_t>& histogram = s.histograms[std::size_t(worker)]->counts;
    if (histogram.empty()) histogram.assign(std::size_t(kLanes) << kBucketBits, 0);
    std::uint32_t* counts = histogram.data();
    float* out = s.plane ? s.plane + std::size_t(y0) * std::size_t(s.width) : nullptr;
    std::vector<float> rowValues(out ? 0 : std::size_t(s.width));  // without a plane
    std::int64_t n = 0;
    State::Peak peak;
    std::vector<std::pair<int, int>> runs;
    for (int y = y0; y < y0 + count; ++y) {
        const float* row = rgb + std::size_t(y - y0) * std::size_t(s.width) * 3;
        s.seeingRuns(y, runs);
        for (const std::pair<int, int>& run : runs) {
            const int begin = run.first, end = run.second;
            // The run's luminances (kept as float) and its largest, then their buckets; the
            // peak is the first texel of the largest luminance in row-major order (a later run
            // or row takes it only when strictly larger).
            float* values = out ? out + n : rowValues.data();
            const double largest =
                runLuminances(row + 3 * std::size_t(begin), std::size_t(end - begin), values);
            for (int x = begin; x < end; ++x)
                ++counts[(bucketOf(values[x - begin]) << kLaneBits) |
                         std::uint32_t(x & (kLanes - 1))];
            n += end - begin;
            if (peak.index >= 0 && !(largest > peak.luminance)) continue;
            // A texel of luminance `largest` has float(largest) among the values: only those
            // are looked at in double.
            const float candidate = float(largest);
            for (int x = begin; x < end; ++x) {
                if (!(values[x - begin] == candidate)) continue;
                const double l = texelLuminance(row + 3 * std::size_t(x));
                if (l == largest) {
                    peak = {std::int64_t(y) * s.width + x, l};
                    break;
                }
            }
        }
    }
    s.counts[block] = n;
    s.peaks[block] = peak;
}

bool LuminanceScanner::needsSecondPass() {
    State& s = *state_;
    s.selectBucket();
    if (s.plane || s.n == 0) return false;
    s.bucketValues.assign(s.counts.size(), {});
    return true;
}

void LuminanceScanner::collect(int y0, int count, const float* rgb) {
    State& s = *state_;
    std::vector<float>& values = s.bucketValues[std::size_t(y0 / s.blockRows)];
    std::vector<std::pair<int, int>> runs;
    for (int y = y0; y < y0 + count; ++y) {
        const float* row = rgb + std::size_t(y - y0) * std::size_t(s.width) * 3;
        s.seeingRuns(y, runs);
        for (const std::pair<int, int>& run : runs)
            for (int x = run.first; x < run.second; ++x) {
                const float f = float(texelLuminance(row + 3 * std::size_t(x)));
                if (bucketOf(f) == s.bucket) values.push_back(f);
            }
    }
}

LuminanceScan LuminanceScanner::finish() {
    State& s = *state_;
    s.selectBucket();
    LuminanceScan out;
    for (const State::Peak& p : s.peaks)
        if (p.index >= 0 && (out.peak < 0 || p.luminance > out.peakLuminance))
            out.peak = p.index, out.peakLuminance = p.luminance;
    if (s.n == 0) return out;
    // The element of rank n / 2: its bucket from the histograms, then its rank among the
    // bucket's values (the same value std::nth_element finds over all of them).
    if (s.plane) {
        // The kept values of the bucket, block by block (a thread pays from 2M values, at
        // about 0.1 ms per million).
        s.bucketValues.assign(s.counts.size(), {});
        const int blocks = int(s.counts.size());
        const int threads = s.n >= (1 << 21) ? std::min(int(s.histograms.size()), blocks) : 1;
        forEachBlock(blocks, threads, [&](int b, int, RowScratch&) {
            const float* values =
                s.plane + std::size_t(b) * std::size_t(s.blockRows) * std::size_t(s.width);
            appendBucketValues(values, std::size_t(s.counts[std::size_t(b)]),
                               std::uint32_t(s.bucket), s.bucketValues[std::size_t(b)]);
        });
    }
    std::vector<float> inBucket;
    for (const std::vector<float>& v : s.bucketValues)
        inBucket.insert(inBucket.end(), v.begin(), v.end());
    const auto mid = inBucket.begin() + std::ptrdiff_t(std::uint64_t(s.n) / 2 - s.below);
    std::nth_element(inBucket.begin(), mid, inBucket.end());
    out.medianLuminance = *mid;
    return out;
}

}  // namespace probe::detail
