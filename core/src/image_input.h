// Internal to core: the pieces of decoding that the whole-image decoder (decode.cpp) and the
// streaming decoder (stream.cpp) share, so that both apply the same checks and pixel rules.
#pragma once

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <memory>
#include <span>

#include "probe/decode.h"

namespace probe::detail {

// Limits decided from the header alone (413), before any pixel is decoded.
void checkLimits(std::uint64_t width, std::uint64_t height, const DecodeLimits& limits);

struct OpenedImage {
    std::unique_ptr<OIIO::Filesystem::IOMemReader> memory;
    std::unique_ptr<OIIO::ImageInput> input;
};

// Tells the format by its magic bytes, walks an OpenEXR header, and opens only that
// OpenImageIO plugin on the bytes (which must outlive the result). Throws Undecodable,
// TooLarge (an OpenEXR dataWindow over the limits).
OpenedImage openImage(std::span<const std::uint8_t> bytes, const DecodeLimits& limits);

// The whole image of an opened file: header limits, pixels, pixel rules (decodeImage's work
// after openImage).
Decoded decodeOpened(OpenedImage& opened, const DecodeOptions& options);

// 8- and 16-bit integer images are sRGB-encoded unless the file says linear.
bool isSrgbEncoded(const OIIO::ImageSpec& spec);

// The pixel rules on `texels` RGB texels decoded as float: sRGB to linear when `srgb`;
// non-finite texels counted and made black; negative ones counted and, on request, clamped.
void applyPixelRules(float* rgb, std::size_t texels, bool srgb, const DecodeOptions& options,
                     PixelCounts& counts);

// After all texels: Unusable "non_finite_pixels" with their count, unless nonfinite=zero.
void rejectNonFinite(const PixelCounts& counts, std::uint64_t texels, const DecodeOptions& options);

}  // namespace probe::detail
