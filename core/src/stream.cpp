// Decode-and-project by bands of scanlines (stream.h). The pixel rules are decode.cpp's:
// 8- and 16-bit integer images are sRGB-encoded unless the file says linear; grey is copied to
// RGB; non-finite and negative pixels follow the options and are counted.
#include "probe/stream.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <vector>

#include "oiio_library.h"
#include "openexr.h"
#include "pfm.h"
#include "radiance.h"
#include "block_analysis.h"
#include "image_input.h"
#include "image_sources.h"
#include "probe/error.h"
#include "probe/error_model.h"
#include "probe/elapsed.h"

namespace probe {

namespace {

using Clock = std::chrono::steady_clock;

// A file opened by name with OpenImageIO (colour as stored, as decode.cpp reads it).
std::unique_ptr<detail::OiioImage> openFile(const std::string& path) {
    std::string why;
    auto in = detail::openOiioFile(path, "PNG/TIFF/JPEG", why);
    if (!in)
        throw Error(ErrorKind::Undecodable, "unsupported_media",
                    "not a decodable image (expected Radiance .hdr, OpenEXR, PFM, TIFF, PNG or "
                    "JPEG, or encoding=float-be|float-le for a raw .float)");
    return in;
}

// The first bytes of a file (all of it when shorter): enough for any header our readers take.
std::vector<std::uint8_t> fileStart(const std::string& path, std::size_t bytes) {
    std::ifstream in(path, std::ios::binary);
    std::vector<std::uint8_t> out(bytes);
    in.read(reinterpret_cast<char*>(out.data()), std::streamsize(bytes));
    out.resize(in ? bytes : std::size_t(std::max<std::streamsize>(in.gcount(), 0)));
    return out;
}

constexpr std::size_t kHeaderBytes = std::size_t(1) << 20;
constexpr std::size_t kFirstHeaderBytes = std::size_t(1) << 16;

// Whether a file is one of the formats our readers know (Radiance, OpenEXR, PFM): such a file
// is read into memory and analysed as an upload is (probe.h), never by OpenImageIO by name.
bool ourFormat(std::span<const std::uint8_t> start) {
    const std::optional<detail::FormatInfo> f = detail::sniffFormat(start);
    return f && (f->format == detail::ImageFormat::Radiance ||
                 f->format == detail::ImageFormat::OpenExr || f->format == detail::ImageFormat::Pfm);
}

// The width and height our readers see in the first bytes of a file of their formats.
std::optional<std::pair<int, int>> ourSize(std::span<const std::uint8_t> start) {
    if (const auto h = detail::readRadianceHeader(start)) return std::pair{h->width, h->height};
    if (detail::sniffFormat(start)->format == detail::ImageFormat::OpenExr) {
        try {
            detail::walkExrHeader(start, {});  // no attribute claims more than the file holds
        } catch (const Error&) {
            return std::nullopt;
        }
        return detail::openExrSize(start);
    }
    if (const auto h = detail::readPfmHeader(start)) return std::pair{h->width, h->height};
    return std::nullopt;
}

// The whole file in one read of its size (not byte by byte: a 1k probe is 1.6 MB).
std::vector<std::uint8_t> wholeFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    const std::streamoff size = in ? std::streamoff(in.tellg()) : -1;
    std::vector<std::uint8_t> bytes(size > 0 ? std::size_t(size) : 0);
    if (size < 0 || !in.seekg(0) ||
        !in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
        throw Error(ErrorKind::Undecodable, "unsupported_media", "cannot read " + path);
    return bytes;
}

void checkStreamable(const ProbeOptions& po) {
    if (po.order < 1 || po.order > 2)
        throw Error(ErrorKind::BadParameter, "bad_parameter", "order must be 1 or 2");
    if (po.layout == Layout::Faces)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "layout=faces needs six images px nx py ny pz nz");
}

// The opened image through the one driver (block_analysis.h), in bands of options.bandRows.
ProbeResult analyzeOiio(std::unique_ptr<detail::OiioImage> in,
                        std::function<std::unique_ptr<detail::OiioImage>()> reopen,
                        const StreamOptions& options, Clock::time_point t0) {
    const detail::RowBlockSource source = detail::oiioSource(
        std::move(in), std::move(reopen), options.probe.decode.limits, options.bandRows);
    Timings timings;
    timings.decodeMs = msSince(t0);
    return detail::analyzeBlocks(source, options.probe, timings);
}

}  // namespace

ProbeResult analyzeProbeFile(const std::string& path, const StreamOptions& options) {
    checkStreamable(options.probe);
    // Radiance, OpenEXR, PFM: our readers decode and project the file's bytes by row blocks
    // (no float image), and those they do not take stream from memory (analyzeProbe).
    if (ourFormat(fileStart(path, 8))) {
        const std::vector<std::uint8_t> bytes = wholeFile(path);
        return analyzeProbe(bytes, options.probe);
    }
    const auto t0 = Clock::now();
    return analyzeOiio(openFile(path), [path] { return openFile(path); }, options, t0);
}

ProbeResult analyzeProbeBytes(std::span<const std::uint8_t> bytes, const StreamOptions& options) {
    checkStreamable(options.probe);
    const auto t0 = Clock::now();
    const DecodeLimits limits = options.probe.decode.limits;
    detail::OpenedImage o = detail::openImage(bytes, limits);
    return analyzeOiio(
        std::move(o.input), [bytes, limits] { return detail::openImage(bytes, limits).input; },
        options, t0);
}

Projection projectFile(const std::string& path, const StreamOptions& options) {
    StreamOptions paper = options;
    paper.probe.frame = Frame::Paper;
    paper.probe.rotateDegrees = 0.0;
    paper.probe.window = Window::None;
    paper.probe.normalize = false;
    paper.probe.errorModel = false;
    paper.probe.sun = paper.probe.autoModel = false;
    const ProbeResult r =
        analyzeOiio(openFile(path), [path] { return openFile(path); }, paper, Clock::now());
    Projection p;
    p.radiance = r.radiance;
    p.stats.min = r.stats.min;
    p.stats.max = r.stats.max;
    p.stats.mean = r.stats.mean;
    p.stats.solidAngleSum = r.stats.solidAngleSum;
    p.stats.peakLuminance = r.stats.peakLuminance;
    return p;
}

bool streamingPays(const std::string& path, const ProbeOptions& options, std::uint64_t minTexels) {
    if (options.decode.raw != RawFloat::No || options.layout == Layout::Faces) return false;
    auto large = [&](int width, int height) {
        return width > 0 && height > 0 &&
               std::uint64_t(width) * std::uint64_t(height) >= minTexels;
    };
    // The first 64 KiB hold the header of nearly every file; an OpenEXR header with large
    // attributes gets the first MiB.
    std::vector<std::uint8_t> start = fileStart(path, kFirstHeaderBytes);
    if (ourFormat(start)) {
        auto size = ourSize(start);
        if (!size && start.size() == kFirstHeaderBytes) size = ourSize(fileStart(path, kHeaderBytes));
        return size && large(size->first, size->second);
    }
    std::string why;
    try {
        const auto in = detail::openOiioFile(path, "PNG/TIFF/JPEG", why);
        return in && in->spec().depth <= 1 && large(in->spec().width, in->spec().height);
    } catch (const Error&) {
        return false;  // no OpenImageIO here: the caller reads the file and says why
    }
}

}  // namespace probe
