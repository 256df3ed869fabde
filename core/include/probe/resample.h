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

// Supersampled: each result texel is the mean of S x S nearest-texel lookups (directionToPixel
// of the source layout) at the directions of an S-times finer equirect grid (texelGeometry),
// S = ceil(sqrt(source texels / result texels)) within [2, 6]: about one sample per source
// texel up to 36 per result texel, so a 4096 x 2048 probe does not alias and costs what a
// 1536 x 768 one does. Nearest lookups never blend across a cube face's edge or the disc's rim.
// `width` = 2 x height, height >= 1; `image` has a shape `layout` accepts (chooseLayout).
// Throws Error(BadParameter, "bad_size") for other sizes.
Image resampleToEquirect(const Image& image, Layout layout, Frame frame,
                         int width = kDefaultEquirectWidth, int height = kDefaultEquirectWidth / 2);

}  // namespace probe
