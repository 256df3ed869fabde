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
#include "streamed_analysis.h"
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

struct Streamed {
    Projection projection;
    LayoutChoice choice{Layout::Equirect, false};
    int width = 0, height = 0;
    PixelCounts counts;
    IrradianceErrorReport errors;
    double decodeMs = 0.0, projectMs = 0.0, errorMs = 0.0;
};

Streamed stream(detail::OiioImage* in, Clock::time_point t0, const StreamOptions& options,
                bool errorModel) {
    const ProbeOptions& po = options.probe;
    const detail::OiioSpec spec = in->spec();
    detail::checkLimits(std::uint64_t(std::max(spec.width, 0)), std::uint64_t(std::max(spec.height, 0)),
                po.decode.limits);
    Streamed out;
    out.width = spec.width;
    out.height = spec.height;
    out.choice = chooseLayout(po.layout, spec.width, spec.height);
    const Layout layout = out.choice.layout;
    if (spec.nchannels < 1) throw Error(ErrorKind::Unusable, "no_channels", "the image has no channels");
    const int colour = spec.nchannels >= 3 ? 3 : 1;
    const bool srgb = spec.srgb;
    const ProjectOptions projectOptions = projectOptionsFor(po);
    Projector projector(layout, spec.width, spec.height, projectOptions);
    std::unique_ptr<BoxFilterStream> copy;
    if (errorModel)
        copy = std::make_unique<BoxFilterStream>(layout, spec.width, spec.height,
                                                 referenceFactor(layout, spec.width, spec.height));
    const int band = spec.tileHeight > 0 ? spec.tileHeight : std::max(1, options.bandRows);
    const std::size_t w = std::size_t(spec.width);
    std::vector<float> read(w * band * colour), rgb(w * band * 3);
    out.decodeMs = msSince(t0);
    for (int y = 0; y < spec.height; y += band) {
        const int n = std::min(band, spec.height - y);
        t0 = Clock::now();
        if (!in->readRows(y, y + n, colour, read.data())) {
            const std::string why = in->error();
            throw Error(ErrorKind::Unusable, "corrupt_image",
                        "the image could not be decoded (truncated or corrupt): " +
                            why.substr(0, std::min<std::size_t>(why.size(), 200)));
        }
        const std::size_t texels = w * n;
        for (std::size_t i = 0; i < texels; ++i)
            for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = read[i * colour + (colour == 3 ? c : 0)];
        detail::applyPixelRules(rgb.data(), texels, srgb, po.decode, out.counts);
        out.decodeMs += msSince(t0);
        t0 = Clock::now();
        projector.addRows(y, n, rgb.data());
        out.projectMs += msSince(t0);
        if (copy) {
            t0 = Clock::now();
            copy->addRows(y, n, rgb.data());
            out.errorMs += msSince(t0);
        }
    }
    detail::rejectNonFinite(out.counts, std::uint64_t(spec.width) * std::uint64_t(spec.height),
                            po.decode);
    t0 = Clock::now();
    out.projection = projector.finish();
    out.projectMs += msSince(t0);
    if (copy) {
        t0 = Clock::now();
        std::vector<double> weights;
        const Image small = copy->finish(&weights);
        out.errors = irradianceErrorsOfCopy(small, weights, layout);
        out.errors.millis += out.errorMs;
    }
    return out;
}


void checkStreamable(const ProbeOptions& po) {
    if (po.order < 1 || po.order > 2)
        throw Error(ErrorKind::BadParameter, "bad_parameter", "order must be 1 or 2");
    if (po.layout == Layout::Faces)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "layout=faces needs six images px nx py ny pz nz");
}

ProbeResult resultOf(Streamed s, const ProbeOptions& po) {
    Timings timings;
    timings.decodeMs = s.decodeMs;
    timings.projectMs = s.projectMs;
    const IrradianceErrorReport errors = s.errors;
    return deriveFromProjection(s.projection, s.choice, s.width, s.height, po, s.counts, timings,
                                [&] { return errors; });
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
    auto in = openFile(path);
    return resultOf(stream(in.get(), t0, options, options.probe.errorModel), options.probe);
}

ProbeResult analyzeProbeBytes(std::span<const std::uint8_t> bytes, const StreamOptions& options) {
    checkStreamable(options.probe);
    detail::OpenedImage o = detail::openImage(bytes, options.probe.decode.limits);
    return detail::analyzeOpened(o, options);
}

ProbeResult detail::analyzeOpened(OpenedImage& o, const StreamOptions& options) {
    checkStreamable(options.probe);
    return resultOf(stream(o.input.get(), Clock::now(), options, options.probe.errorModel),
                    options.probe);
}

Projection projectFile(const std::string& path, const StreamOptions& options) {
    auto in = openFile(path);
    return stream(in.get(), Clock::now(), options, false).projection;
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
