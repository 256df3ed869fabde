// Radiance RGBE (.hdr) files written with run-length encoded scanlines (Greg Ward's "new"
// RLE, what three.js's HDRLoader, Babylon's HDRTools and OpenImageIO all read) and mantissas
// rounded to nearest: decoded as m/256 * 2^(e-128) (OpenImageIO, stb_image, Babylon) a value
// is within half a mantissa step of the float written, with no bias.
#pragma once

#include <string>

#include "probe/image.h"

namespace probe_bench {

// Throws std::runtime_error when the file cannot be written.
void writeRgbe(const std::string& path, const probe::Image& image);

}  // namespace probe_bench
