// A probe of any layout resampled into a small equirect image (the preview's background and
// the web page's environment), in a requested frame. Texel (x, y) of the result shows the
// direction of the equirect convention of layout.h, (cos phi sin theta, cos theta,
// sin phi sin theta), read as a direction of `frame`: with frame = threejs it is what three.js
// shows for the image as an equirect background; with frame = paper it is the mirror image in x.
// The shaders sample it with u = atan2(z, x)/(2 pi) + 0.5, t = acos(y)/pi (top row first).
#pragma once

#include "probe/frame.h"
#include "probe/image.h"
#include "probe/layout.h"

namespace probe {

constexpr int kDefaultEquirectWidth = 256;

// Box filter where the source is finer than the result: every source texel's radiance goes,
// weighted by its exact solid angle, to the result texel its direction falls in. Result texels
// that receive fewer than four source texels (a coarse source, the poles) are supersampled
// instead: the mean of 4 x 4 nearest-texel lookups through directionToPixel.
// `width` = 2 x height, height >= 1; `image` has a shape `layout` accepts (chooseLayout).
// Throws Error(BadParameter, "bad_size") for other sizes.
Image resampleToEquirect(const Image& image, Layout layout, Frame frame,
                         int width = kDefaultEquirectWidth, int height = kDefaultEquirectWidth / 2);

}  // namespace probe
