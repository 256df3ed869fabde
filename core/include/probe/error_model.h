// How good is the SH approximation for this probe? (The paper's central claim, 9 coefficients
// are enough for diffuse lighting, measured on the user's own probe.)
//
//  - boxDownsample: an energy-preserving box filter in the probe's own layout. A k x k block
//    of texels is exactly one texel of the k-times coarser image of the same layout, and exact
//    solid angles are additive, so the coarse texel holds sum(L omega)/sum(omega) and the
//    integral of L (hence L00) is unchanged.
//  - irradianceErrors: brute-force irradiance E(n) = sum L omega max(0, n.d) over the texels of
//    a small box-filtered copy (about 64 x 32 equirect, 64 x 64 disc, 6 x 24 x 24 cube texels),
//    against the order-0..4 SH irradiance of the same copy, at 64 Fibonacci normals; errors
//    of Rec. 709 luminance, relative to the mean brute-force irradiance over those normals.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "probe/coefficients.h"
#include "probe/image.h"
#include "probe/layout.h"
#include "probe/projection.h"
#include "probe/sh.h"

namespace probe {

// Whether `factor` divides the image's sizes (and the face size of a cube layout).
bool canDownsample(Layout layout, int width, int height, int factor);
// Throws Error(BadParameter) when !canDownsample.
Image boxDownsample(const Image& image, Layout layout, int factor);

struct ErrorStat {
    double mean = 0.0, max = 0.0;
};

struct IrradianceErrorReport {
    std::array<ErrorStat, kMaxOrder + 1> byOrder{};  // orders 0..4 (order 3 = order 2: A3 = 0)
    int normals = 0;
    int referenceWidth = 0, referenceHeight = 0;  // the box-filtered copy
    double millis = 0.0;
};

IrradianceErrorReport irradianceErrors(const Image& image, Layout layout);

// The same box filter fed row by row (streaming decoders): rows top to bottom.
class BoxFilterStream {
  public:
    BoxFilterStream(Layout layout, int width, int height, int factor);
    ~BoxFilterStream();
    BoxFilterStream(BoxFilterStream&&) noexcept;
    void addRows(int y0, int count, const float* rgb);
    // Rows y0 .. y0 + count - 1 of whole coarse rows (y0 and count multiples of the factor, or
    // the block ends the image), in any order and from several threads at once, each row once
    // (row-block decoders): the same sums as addRows, each coarse row summed by one call.
    void addBlock(int y0, int count, const float* rgb);
    // The coarse image, and each coarse texel's solid angle (sum of its block's).
    Image finish(std::vector<double>* weights = nullptr);

  private:
    struct State;
    std::unique_ptr<State> state_;
};

// The factor of the error model's reference copy for an image of this layout and size.
int referenceFactor(Layout layout, int width, int height);
// The error model from a reference copy made by BoxFilterStream (weights from its finish()).
IrradianceErrorReport irradianceErrorsOfCopy(const Image& copy, const std::vector<double>& weights,
                                             Layout layout);

// Relative coefficient difference max_{k,c} |a - b| / max_{k,c} |b| (orders as in b).
double relativeCoefficientError(const RadianceSH& a, const RadianceSH& b);

}  // namespace probe
