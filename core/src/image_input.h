// Internal to core: the pieces of decoding that every reader's source (image_sources.cpp),
// decode.cpp and stream.cpp share, so that all apply the same checks and pixel rules.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "oiio_plugin.h"
#include "probe/decode.h"

namespace probe::detail {

// The side of a raw .float of this many bytes. Throws Unusable "not_raw_float" when it is not
// 12 N^2 bytes.
int rawFloatSide(std::size_t bytes);

// Limits decided from the header alone (413), before any pixel is decoded.
void checkLimits(std::uint64_t width, std::uint64_t height, const DecodeLimits& limits);

// The formats we accept, told by their magic bytes (our own check in front of any reader, so
// that OpenImageIO never runs plugins we do not use on untrusted bytes).
enum class ImageFormat { Radiance, OpenExr, Pfm, Tiff, Png, Jpeg };
struct FormatInfo {
    ImageFormat format;
    const char* plugin;     // OpenImageIO format name
    const char* extension;  // for the name OpenImageIO is given
};
std::optional<FormatInfo> sniffFormat(std::span<const std::uint8_t> bytes);

// Throws Undecodable "unsupported_media": not one of the formats above (`detail` says more).
[[noreturn]] void notAnImage(const std::string& detail);

// OpenEXR's header checks before any reader sees the bytes (decode.cpp). Throws Unusable
// (corrupt header), TooLarge (a data window or tile over the limits).
void walkExrHeader(std::span<const std::uint8_t> bytes, const DecodeLimits& limits);

// An image opened with OpenImageIO (libprobe_oiio.so, loaded on first use).
struct OpenedImage {
    std::unique_ptr<OiioImage> input;
};

// Tells the format by its magic bytes, walks an OpenEXR header, and opens only that
// OpenImageIO plugin on the bytes (which must outlive the result). Throws Undecodable (also
// when this build cannot load OpenImageIO: the message says so), TooLarge (an OpenEXR
// dataWindow over the limits).
OpenedImage openImage(std::span<const std::uint8_t> bytes, const DecodeLimits& limits);

// The pixel rules on `texels` RGB texels decoded as float: sRGB to linear when `srgb`;
// non-finite texels counted and made black; negative ones counted and, on request, clamped.
void applyPixelRules(float* rgb, std::size_t texels, bool srgb, const DecodeOptions& options,
                     PixelCounts& counts);

// After all texels: Unusable "non_finite_pixels" with their count, unless nonfinite=zero.
void rejectNonFinite(const PixelCounts& counts, std::uint64_t texels, const DecodeOptions& options);

}  // namespace probe::detail
