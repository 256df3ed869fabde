// Decoding from memory: our readers (Radiance, OpenEXR, PFM) for the files they take,
// OpenImageIO (libprobe_oiio.so, loaded on first use) for the rest, and Debevec's raw .float.
#include "probe/decode.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <optional>

#include "image_input.h"
#include "oiio_library.h"
#include "openexr.h"
#include "openexr_blocks.h"
#include "pfm.h"
#include "probe/error.h"
#include "radiance.h"
#include "radiance_decode.h"
#include "image_sources.h"

namespace probe {

namespace detail {

using probe::Error;

constexpr int kHeaderBytesPerTexel = 3 * sizeof(float);

static std::string sizeText(std::uint64_t w, std::uint64_t h) {
    return std::to_string(w) + "x" + std::to_string(h);
}

// Limits decided from the header alone (413), before any pixel is decoded.
void checkLimits(std::uint64_t w, std::uint64_t h, const DecodeLimits& limits) {
    if (w == 0 || h == 0)
        throw Error(ErrorKind::Unusable, "empty_image", "the image has no pixels");
    const std::uint64_t texels = w * h;
    if (w > (1u << 30) || h > (1u << 30) || texels > limits.maxPixels)
        throw Error(ErrorKind::TooLarge, "too_many_pixels",
                    "the image is " + sizeText(w, h) + " (" + std::to_string(texels) +
                        " pixels); the limit is " + std::to_string(limits.maxPixels) + " pixels");
    if (texels * kHeaderBytesPerTexel > limits.maxDecodedBytes)
        throw Error(ErrorKind::TooLarge, "too_many_bytes",
                    "decoding " + sizeText(w, h) + " would take " +
                        std::to_string(texels * kHeaderBytesPerTexel) + " bytes; the limit is " +
                        std::to_string(limits.maxDecodedBytes));
}

// Debevec's raw .float: N x N RGB float32.
int rawFloatSide(std::size_t bytes) {
    const std::size_t texels = bytes / kHeaderBytesPerTexel;
    const auto side = std::size_t(std::llround(std::sqrt(double(texels))));
    if (bytes == 0 || bytes % kHeaderBytesPerTexel != 0 || side * side != texels)
        throw Error(ErrorKind::Unusable, "not_raw_float",
                    "a raw .float probe is N x N RGB float32 (12 N^2 bytes); " +
                        std::to_string(bytes) + " bytes is not of that size");
    return int(side);
}

}  // namespace detail

namespace {

using detail::checkLimits;
using detail::kHeaderBytesPerTexel;

// ---------------------------------------------------------------- OpenEXR header walk

// OpenEXR 3.1 allocates what an attribute's size field claims before reading it, so a
// 100-byte file can ask for gigabytes. Walk the header(s) first: every attribute must fit in
// the bytes that remain, and a dataWindow must pass the pixel limits.
// Layout: magic (4), version (4), then per header: attributes {name\0 type\0 int32 size,
// value}, closed by an empty name; a multi-part file closes its list of headers with one more
// empty name.
struct ExrWalk {
    std::span<const std::uint8_t> b;
    std::size_t at = 8;

    std::string cstring(std::size_t maxLength) {
        std::string out;
        while (at < b.size() && b[at] != 0) {
            if (out.size() >= maxLength) corrupt("an attribute name is too long");
            out += char(b[at++]);
        }
        if (at >= b.size()) corrupt("the header is truncated");
        ++at;  // the terminating zero
        return out;
    }
    std::int32_t int32() {
        if (b.size() - at < 4) corrupt("the header is truncated");
        const std::uint32_t v = std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 |
                                std::uint32_t(b[at + 2]) << 16 | std::uint32_t(b[at + 3]) << 24;
        at += 4;
        return std::int32_t(v);
    }
    [[noreturn]] static void corrupt(const std::string& why) {
        throw Error(ErrorKind::Unusable, "corrupt_image", "corrupt OpenEXR header: " + why);
    }
};

// What the walk keeps of one header.
struct ExrPart {
    std::int64_t x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // the data window (empty: none met)
    std::uint64_t tileW = 0, tileH = 0;
    int compression = -1;
    std::uint64_t lineBytes = 0;  // one scanline of every channel; 0: subsampled or unknown
    std::uint64_t texels() const {
        return x1 < x0 ? 0 : std::uint64_t(x1 - x0 + 1) * (y1 - y0 + 1);
    }
};

// A chlist value (name\0, int32 type, pLinear and 3 reserved bytes, int32 x and y sampling,
// ..., an empty name): the bytes of one scanline of all channels, 0 unless all are sampled 1:1
// and of a known type (uint 4, half 2, float 4 bytes).
std::uint64_t chlistLineBytes(ExrWalk w, std::uint64_t width) {
    std::uint64_t bytes = 0;
    for (;;) {
        if (w.cstring(255).empty()) return bytes;
        const std::int32_t type = w.int32();
        w.at += 4;
        const std::int32_t xs = w.int32(), ys = w.int32();
        if (type < 0 || type > 2 || xs != 1 || ys != 1) return 0;
        bytes += width * (type == 1 ? 2 : 4);
    }
}

// The most texels of one tile: the image's own, or this many for a small image. OpenEXR
// allocates a buffer of a whole tile, so a tiny file declaring huge tiles (15632 x 4096 on a
// 64 x 32 image: 768 MB and seconds of page faults for 1.3 kB) is refused from its header.
constexpr std::uint64_t kMinTileTexelLimit = std::uint64_t(1) << 22;

void checkTile(const ExrPart& part) {
    const std::uint64_t limit = std::max(part.texels(), kMinTileTexelLimit);
    const std::uint64_t tile = part.tileW * part.tileH;
    if (tile > limit)
        throw Error(ErrorKind::TooLarge, "too_many_pixels",
                    "a tile of the image is " + detail::sizeText(part.tileW, part.tileH) + " (" +
                        std::to_string(tile) + " pixels); a tile may hold the image's pixels or " +
                        std::to_string(kMinTileTexelLimit) + ", whichever is more");
}

// The bytes OpenEXR's RLE decoder (rleUncompress) makes of `data`: a negative count byte -n
// copies the n bytes after it, a count n >= 0 repeats the next byte n + 1 times. nullopt: a run
// reaches past the data.
std::optional<std::uint64_t> rleExpandedSize(std::span<const std::uint8_t> data) {
    std::uint64_t out = 0;
    std::size_t i = 0;
    while (i < data.size()) {
        const int count = static_cast<std::int8_t>(data[i++]);
        const std::size_t taken = count < 0 ? std::size_t(-count) : 1;
        if (taken > data.size() - i) return std::nullopt;
        out += count < 0 ? taken : std::uint64_t(count) + 1;
        i += taken;
    }
    return out;
}

// Every RLE chunk (one scanline) of a single-part scanline file expands to exactly its
// scanline's bytes. OpenEXR decodes a scanline whose data expands to fewer bytes without an
// error, its tail from whatever its buffer held before (so two readers differ, and neither is
// the image): such a file is refused, whichever reader would decode it. `table`: where the
// chunk offset table starts. A damaged table is left to OpenEXR's own checks.
void checkRleScanlines(std::span<const std::uint8_t> b, std::size_t table, const ExrPart& part) {
    const std::uint64_t height = std::uint64_t(part.y1 - part.y0 + 1);
    const std::uint64_t chunks = table + 8 * height;
    if (part.lineBytes == 0 || chunks > b.size()) return;
    for (std::uint64_t y = 0; y < height; ++y) {
        ExrWalk entry{b, std::size_t(table + 8 * y)};
        const std::uint64_t low = std::uint32_t(entry.int32());
        const std::uint64_t at = low | std::uint64_t(std::uint32_t(entry.int32())) << 32;
        if (at < chunks || at > b.size() - 8) continue;
        ExrWalk chunk{b, std::size_t(at)};
        const std::int32_t chunkY = chunk.int32(), size = chunk.int32();
        if (chunkY != part.y0 + std::int64_t(y) || size < 0 ||
            std::uint64_t(size) > b.size() - chunk.at)
            continue;
        if (std::uint64_t(size) >= part.lineBytes) continue;  // stored as it is
        const std::optional<std::uint64_t> expanded =
            rleExpandedSize(b.subspan(chunk.at, std::size_t(size)));
        if (expanded == part.lineBytes) continue;
        throw Error(ErrorKind::Unusable, "corrupt_image",
                    "the image could not be decoded (truncated or corrupt): OpenEXR RLE data of "
                    "scanline " +
                        std::to_string(chunkY) + " expands to " +
                        (expanded ? std::to_string(*expanded) + " bytes" : "past its end") +
                        ", not " + std::to_string(part.lineBytes));
    }
}

}  // namespace

namespace detail {

std::optional<FormatInfo> sniffFormat(std::span<const std::uint8_t> b) {
    auto starts = [&](std::initializer_list<std::uint8_t> magic) {
        if (b.size() < magic.size()) return false;
        return std::equal(magic.begin(), magic.end(), b.begin());
    };
    if (starts({'#', '?'})) return FormatInfo{ImageFormat::Radiance, "hdr", "hdr"};
    if (starts({0x76, 0x2f, 0x31, 0x01})) return FormatInfo{ImageFormat::OpenExr, "openexr", "exr"};
    if (starts({'P', 'F'}) || starts({'P', 'f'})) return FormatInfo{ImageFormat::Pfm, "pnm", "pfm"};
    if (starts({'I', 'I', 0x2a, 0x00}) || starts({'M', 'M', 0x00, 0x2a}))
        return FormatInfo{ImageFormat::Tiff, "tiff", "tif"};
    if (starts({0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a}))
        return FormatInfo{ImageFormat::Png, "png", "png"};
    if (starts({0xff, 0xd8, 0xff})) return FormatInfo{ImageFormat::Jpeg, "jpeg", "jpg"};
    return std::nullopt;
}

void notAnImage(const std::string& detail) {
    throw Error(ErrorKind::Undecodable, "unsupported_media",
                "not a decodable image" + detail +
                    " (expected Radiance .hdr, OpenEXR, PFM, TIFF, PNG or JPEG, or "
                    "encoding=float-be|float-le for a raw .float)");
}

void walkExrHeader(std::span<const std::uint8_t> b, const DecodeLimits& limits) {
    ExrWalk w{b};
    if (b.size() < 8) ExrWalk::corrupt("the header is truncated");
    const std::uint32_t flags =
        std::uint32_t(b[5]) | std::uint32_t(b[6]) << 8 | std::uint32_t(b[7]) << 16;
    const bool tiled = flags & 0x2;                        // bit 9 of the version field
    const bool deep = flags & 0x8;                         // bit 11
    const bool multipart = flags & 0x10;                   // bit 12
    const std::size_t maxName = (flags & 0x4) ? 255 : 31;  // bit 10: long names
    for (int part = 0;; ++part) {
        bool any = false;
        ExrPart p;
        std::optional<ExrWalk> channels;
        for (;;) {
            const std::string name = w.cstring(maxName);
            if (name.empty()) break;
            any = true;
            const std::string type = w.cstring(maxName);
            const std::int32_t size = w.int32();
            if (size < 0 || std::size_t(size) > b.size() - w.at)
                ExrWalk::corrupt("attribute " + name.substr(0, 32) + " claims " +
                                 std::to_string(size) + " bytes, more than the file holds");
            const std::size_t end = w.at + std::size_t(size);
            if (name == "dataWindow" && type == "box2i" && size == 16) {
                p.x0 = w.int32(), p.y0 = w.int32(), p.x1 = w.int32(), p.y1 = w.int32();
                if (p.x1 < p.x0 || p.y1 < p.y0) ExrWalk::corrupt("the data window is empty");
                checkLimits(std::uint64_t(p.x1 - p.x0 + 1), std::uint64_t(p.y1 - p.y0 + 1), limits);
            } else if (name == "tiles" && type == "tiledesc" && size == 9) {
                p.tileW = std::uint32_t(w.int32());
                p.tileH = std::uint32_t(w.int32());
            } else if (name == "compression" && type == "compression" && size == 1) {
                p.compression = b[w.at];
            } else if (name == "channels" && type == "chlist") {
                channels = ExrWalk{b.first(end), w.at};
            }
            w.at = end;
        }
        if (p.tileW && p.tileH) checkTile(p);
        if (!multipart && !tiled && !deep && p.compression == 1 && channels && p.texels()) {
            p.lineBytes = chlistLineBytes(*channels, std::uint64_t(p.x1 - p.x0 + 1));
            checkRleScanlines(b, w.at, p);
        }
        if (!multipart || !any || part > 64) break;
    }
}

}  // namespace detail

namespace detail {

namespace {

// What a build without OpenImageIO cannot read, for its error message.
std::string needsOpenImageIo(const FormatInfo& f) {
    switch (f.format) {
        case ImageFormat::Radiance:
            return "this .hdr file (our reader does not take it) without OpenImageIO";
        case ImageFormat::OpenExr:
            return "this .exr file (our reader does not take it) without OpenImageIO";
        case ImageFormat::Pfm:
            return "this .pfm file (our reader does not take it) without OpenImageIO";
        default:
            return "PNG/TIFF/JPEG";
    }
}

}  // namespace

OpenedImage openImage(std::span<const std::uint8_t> bytes, const DecodeLimits& limits) {
    if (bytes.empty()) throw Error(ErrorKind::Undecodable, "empty_body", "the probe file is empty");
    const std::optional<FormatInfo> format = sniffFormat(bytes);
    if (!format) notAnImage("");
    if (format->format == ImageFormat::OpenExr) walkExrHeader(bytes, limits);
    OpenedImage o;
    std::string why;
    o.input = openOiioMemory(bytes, format->plugin, std::string("probe.") + format->extension,
                             needsOpenImageIo(*format), why);
    if (!o.input)
        notAnImage(std::string(": a ") + format->extension + " header that cannot be read" +
                   (why.empty()
                        ? ""
                        : " (" + why.substr(0, std::min<std::size_t>(why.size(), 160)) + ")"));
    return o;
}

static float srgbToLinear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

// Whether every float is finite with its sign bit clear (then no rule applies), in one pass
// the compiler vectorises: a sign bit, or an exponent of all ones (Inf, NaN), marks a float.
static bool allFiniteAndPositive(const float* values, std::size_t n) {
    std::uint32_t marked = 0;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t u;
        std::memcpy(&u, values + i, sizeof u);
        marked |= (u & 0x80000000u) | std::uint32_t((u & 0x7f800000u) == 0x7f800000u);
    }
    return marked == 0;
}

void applyPixelRules(float* rgb, std::size_t texels, bool srgb, const DecodeOptions& options,
                     PixelCounts& counts) {
    if (!srgb && allFiniteAndPositive(rgb, texels * 3)) return;
    for (std::size_t i = 0; i < texels; ++i) {
        float* p = rgb + i * 3;
        if (srgb)
            for (int c = 0; c < 3; ++c) p[c] = srgbToLinear(p[c]);
        if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) {
            ++counts.nonfinite;
            p[0] = p[1] = p[2] = 0.0f;  // black; the whole image is refused unless nonfinite=zero
            continue;
        }
        if (p[0] < 0 || p[1] < 0 || p[2] < 0) {
            ++counts.negative;
            if (options.negative == NegativePolicy::Clamp)
                for (int c = 0; c < 3; ++c) p[c] = std::max(p[c], 0.0f);
        }
    }
}

void rejectNonFinite(const PixelCounts& counts, std::uint64_t texels,
                     const DecodeOptions& options) {
    if (counts.nonfinite > 0 && options.nonfinite == NonFinitePolicy::Reject)
        throw Error(ErrorKind::Unusable, "non_finite_pixels",
                    std::to_string(counts.nonfinite) + " of " + std::to_string(texels) +
                        " pixels are NaN or infinite; pass nonfinite=zero to treat them as black");
}

}  // namespace detail

namespace {

using detail::OiioImage;
using detail::OiioSpec;
using detail::OpenedImage;

ImageHeader headerOf(const OiioImage& input) {
    const OiioSpec& spec = input.spec();
    return {spec.width, spec.height, spec.nchannels, spec.formatName};
}

// The header as our readers see it, for the files they take; nullopt: OpenImageIO's to read.
std::optional<ImageHeader> ourHeader(std::span<const std::uint8_t> bytes,
                                     const detail::FormatInfo& format,
                                     const DecodeOptions& options) {
    switch (format.format) {
        case detail::ImageFormat::Radiance:
            if (options.radiance == RadianceReader::Fast)
                if (const auto h = detail::readRadianceHeader(bytes))
                    return ImageHeader{h->width, h->height, 3, "hdr"};
            break;
        case detail::ImageFormat::OpenExr:
            if (options.openexr == OpenExrReader::Fast)
                if (const auto scan = detail::scanOpenExr(bytes))
                    return ImageHeader{scan->width, scan->height, scan->channels, "openexr"};
            break;
        case detail::ImageFormat::Pfm:
            if (options.pfm == PfmReader::Fast)
                if (const auto h = detail::takePfm(bytes, options.limits))
                    return ImageHeader{h->width, h->height, h->channels, "pnm"};
            break;
        default:
            break;
    }
    return std::nullopt;
}

}  // namespace

ImageHeader readHeader(std::span<const std::uint8_t> bytes, const DecodeOptions& options) {
    if (options.raw != RawFloat::No) {
        const int side = detail::rawFloatSide(bytes.size());
        checkLimits(std::uint64_t(side), std::uint64_t(side), options.limits);
        return {side, side, 3, "float"};
    }
    if (bytes.empty()) throw Error(ErrorKind::Undecodable, "empty_body", "the probe file is empty");
    const std::optional<detail::FormatInfo> format = detail::sniffFormat(bytes);
    if (!format) detail::notAnImage("");
    if (format->format == detail::ImageFormat::OpenExr) detail::walkExrHeader(bytes, options.limits);
    std::optional<ImageHeader> header = ourHeader(bytes, *format, options);
    if (!header) {
        OpenedImage o = detail::openImage(bytes, options.limits);
        header = headerOf(*o.input);
    }
    checkLimits(std::uint64_t(std::max(header->width, 0)),
                std::uint64_t(std::max(header->height, 0)), options.limits);
    return *header;
}

Decoded decodeImage(std::span<const std::uint8_t> bytes, const DecodeOptions& options) {
    return detail::withOpenExrFallback(options, [&](const DecodeOptions& decode) {
        const detail::RowBlockSource source = detail::openSource(bytes, decode);
        return detail::decodeBlocks(source, options, source.header);
    });
}

}  // namespace probe
