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
inline double texelLuminance(const float* t) { return 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]; }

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
// once). Memory: a float per texel (a third of the decoded image, from the scratch pool) and a
// 256 KiB histogram per worker; the median is then found among the values of the histogram's
// one bucket that holds it.
class LuminanceScanner {
  public:
    // Blocks start at multiples of blockRows (the last may be shorter).
    LuminanceScanner(Layout layout, int width, int height, int blockRows, int workers);
    ~LuminanceScanner();
    void addBlock(int y0, int count, const float* rgb, int worker);
    LuminanceScan finish();

  private:
    struct State;
    std::unique_ptr<State> state_;
};

// extractSun with the scan done and `coarse` the error model's box-filtered copy of the probe
// (BoxFilterStream at referenceFactor).
SunExtraction extractSun(TexelRows& rows, Layout layout, int width, int height,
                         const RadianceSH& full, const LuminanceScan& scan, const Image& coarse);

}  // namespace probe::detail
