// Internal to core: the sun detector (sun.h) in the analysis's two passes. The first pass, the
// one that decodes and projects the image by row blocks, also takes what the detector needs of
// every texel: the peak texel and the median luminance (LuminanceScanner). The steps after it
// (region, inpainting, the light, the residual, the errors) read only the texels around the
// peak, through TexelRows: rows of the image, or rows the source decodes again on demand.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "probe/image.h"
#include "probe/sun.h"
#include "texel_rows.h"

namespace probe::detail {

// Rec. 709 luminance of an RGB texel, in double.
inline double texelLuminance(const float* t) {
    return 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
}

// Whether texel (px, py) of a disc layout (angular, mirror ball) of this width has its centre
// inside the disc.
inline bool insideDisc(int width, int px, int py) {
    const double half = 0.5 * width;
    const double u = (px + 0.5 - half) / half, v = (half - py - 0.5) / half;
    return u * u + v * v <= 1.0;
}

// What the detector takes from every texel that sees a direction: the first texel of the
// largest luminance in row-major order, and the median luminance (the element of rank n / 2,
// as float).
struct LuminanceScan {
    std::int64_t peak = -1;  // y * width + x; -1: no texel sees a direction
    double peakLuminance = 0.0;
    double medianLuminance = 0.0;
};

// The luminance scan fed by blocks of rows from several threads at once (any order, each row
// once). The median is found among the values of the one histogram bucket that holds it
// (2^14 buckets, 128 KiB of counts per worker, pooled). keepValues: a float per texel is kept (a
// third of the decoded image, from the scratch pool) and the bucket's values come from it; else,
// for bounded memory, a second pass over the rows brings them (needsSecondPass, collect).
class LuminanceScanner {
  public:
    // Blocks start at multiples of blockRows (the last may be shorter).
    LuminanceScanner(Layout layout, int width, int height, int blockRows, int workers,
                     bool keepValues = true);
    ~LuminanceScanner();
    void addBlock(int y0, int count, const float* rgb, int worker);
    // After the first pass: whether the rows must be given again to collect (each block once,
    // from any thread) before finish.
    bool needsSecondPass();
    void collect(int y0, int count, const float* rgb);
    LuminanceScan finish();

  private:
    struct State;
    std::unique_ptr<State> state_;
};

// Images of more texels than this scan the rows twice for the sun's median instead of keeping a
// float per texel (16 MiB at this size).
constexpr std::int64_t kSunPlaneTexels = std::int64_t(1) << 22;

// extractSun with the scan done and `coarse` the error model's box-filtered copy of the probe
// (BoxFilterStream at referenceFactor).
SunExtraction extractSun(TexelRows& rows, Layout layout, int width, int height,
                         const RadianceSH& full, const LuminanceScan& scan, const Image& coarse);

}  // namespace probe::detail
