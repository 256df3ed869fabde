// Decoding probe images from memory (Radiance .hdr, OpenEXR, PFM, TIFF, PNG, JPEG) and
// Debevec's raw .float: our own readers for the common Radiance, OpenEXR and PFM files, and
// OpenImageIO for every other file, loaded on first use (a build or machine without it still
// reads those; the others are refused as undecodable, saying so). Limits are checked from the header, before any pixel
// is decoded. 8- and 16-bit integer images (PNG, JPEG, integer TIFF) are sRGB-encoded and
// converted to linear; float images are taken as linear.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "probe/image.h"

namespace probe {

enum class NonFinitePolicy { Reject, Zero };  // `nonfinite=reject|zero`
enum class NegativePolicy { Keep, Clamp };    // `negative=keep|clamp`
// Debevec's raw .float: square, RGB float32, rows top-down, no header.
enum class RawFloat { No, BigEndian, LittleEndian };

struct DecodeLimits {
    std::uint64_t maxPixels = std::uint64_t(16384) * 8192;   // texels per image
    std::uint64_t maxDecodedBytes = std::uint64_t(2) << 30;  // float RGB bytes after decoding
};

// Radiance .hdr: our own reader (radiance.h: files it cannot take unambiguously go to
// OpenImageIO), or OpenImageIO always (the test oracle and the benchmarks' baseline).
enum class RadianceReader { Fast, OpenImageIO };
// OpenEXR: OpenEXR's library read by row blocks on every core, straight into floats, for the
// common files (one part, scanlines, R G B [A] of one float type; core/src/openexr.h); others
// and any file it fails on go to OpenImageIO. Or OpenImageIO always (the oracle, the baseline).
enum class OpenExrReader { Fast, OpenImageIO };
// PFM: our own reader (core/src/pfm.h: one of the usual headers, scale 1 or -1, exactly the
// pixels' bytes; others go to OpenImageIO), or OpenImageIO always (the test oracle).
enum class PfmReader { Fast, OpenImageIO };

struct DecodeOptions {
    DecodeLimits limits;
    NonFinitePolicy nonfinite = NonFinitePolicy::Reject;
    NegativePolicy negative = NegativePolicy::Keep;
    RawFloat raw = RawFloat::No;
    RadianceReader radiance = RadianceReader::Fast;
    OpenExrReader openexr = OpenExrReader::Fast;
    PfmReader pfm = PfmReader::Fast;
    // Decoding threads (Radiance and OpenEXR row blocks); 0: one per hardware thread. Results
    // are the same bits for every count.
    int threads = 0;
};

struct ImageHeader {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::string format;  // OpenImageIO's format name ("hdr", "openexr", ...) or "float"
};

struct PixelCounts {
    std::uint64_t negative = 0;   // texels with a negative channel (after the policy: before it)
    std::uint64_t nonfinite = 0;  // texels with a NaN or Inf channel
};

struct Decoded {
    Image image;
    ImageHeader header;
    PixelCounts counts;
};

// Reads only the header. Throws Error: Undecodable (415), TooLarge (413).
ImageHeader readHeader(std::span<const std::uint8_t> bytes, const DecodeOptions& options);

// Header, limits, then pixels. Throws Error: Undecodable, TooLarge, Unusable (non-finite
// pixels under NonFinitePolicy::Reject, with their count in the message).
Decoded decodeImage(std::span<const std::uint8_t> bytes, const DecodeOptions& options);

}  // namespace probe
