// PNG encoding to memory with libpng (RGBA8, sRGB).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace probe::render::detail {

// `rgba` holds width x height RGBA8 pixels bottom row first (as glReadPixels gives them);
// the PNG is written top row first, with zlib level `compression` (0..9).
// Returns false with `error` set on failure.
bool encodePngBottomUp(const std::uint8_t* rgba, int width, int height, int compression,
                       std::vector<std::uint8_t>& png, std::string& error);

}  // namespace probe::render::detail
