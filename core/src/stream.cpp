// Decode-and-project by bands of scanlines (stream.h). The pixel rules are decode.cpp's:
// 8- and 16-bit integer images are sRGB-encoded unless the file says linear; grey is copied to
// RGB; non-finite and negative pixels follow the options and are counted.
#include "probe/stream.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "streamed_analysis.h"
#include "probe/error.h"
#include "probe/error_model.h"
#include "probe/elapsed.h"

namespace probe {

namespace {

using Clock = std::chrono::steady_clock;

std::unique_ptr<OIIO::ImageInput> openFile(const std::string& path) {
    // As decode.cpp: colour is radiance, alpha no coverage to premultiply by.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        (void)OIIO::geterror();
        throw Error(ErrorKind::Undecodable, "unsupported_media",
                    "not a decodable image (expected Radiance .hdr, OpenEXR, PFM, TIFF, PNG or "
                    "JPEG, or encoding=float-be|float-le for a raw .float)");
    }
    return in;
}

struct Streamed {
    Projection projection;
    LayoutChoice choice{Layout::Equirect, false};
    int width = 0, height = 0;
    PixelCounts counts;
    IrradianceErrorReport errors;
    double decodeMs = 0.0, projectMs = 0.0, errorMs = 0.0;
};

Streamed stream(OIIO::ImageInput* in, Clock::time_point t0, const StreamOptions& options,
                bool errorModel) {
    const ProbeOptions& po = options.probe;
    const OIIO::ImageSpec spec = in->spec();
    detail::checkLimits(std::uint64_t(std::max(spec.width, 0)), std::uint64_t(std::max(spec.height, 0)),
                po.decode.limits);
    Streamed out;
    out.width = spec.width;
    out.height = spec.height;
    out.choice = chooseLayout(po.layout, spec.width, spec.height);
    const Layout layout = out.choice.layout;
    if (spec.nchannels < 1) throw Error(ErrorKind::Unusable, "no_channels", "the image has no channels");
    const int colour = spec.nchannels >= 3 ? 3 : 1;
    const bool srgb = detail::isSrgbEncoded(spec);
    ProjectOptions projectOptions;
    projectOptions.order = po.order;
    Projector projector(layout, spec.width, spec.height, projectOptions);
    std::unique_ptr<BoxFilterStream> copy;
    if (errorModel)
        copy = std::make_unique<BoxFilterStream>(layout, spec.width, spec.height,
                                                 referenceFactor(layout, spec.width, spec.height));
    const int band = spec.tile_height > 0 ? spec.tile_height : std::max(1, options.bandRows);
    const std::size_t w = std::size_t(spec.width);
    std::vector<float> read(w * band * colour), rgb(w * band * 3);
    out.decodeMs = msSince(t0);
    for (int y = 0; y < spec.height; y += band) {
        const int n = std::min(band, spec.height - y);
        t0 = Clock::now();
        const bool ok = spec.tile_width > 0
                            ? in->read_tiles(0, 0, 0, spec.width, y, y + n, 0, 1, 0, colour,
                                             OIIO::TypeDesc::FLOAT, read.data())
                            : in->read_scanlines(0, 0, y, y + n, 0, 0, colour, OIIO::TypeDesc::FLOAT,
                                                 read.data());
        if (!ok) {
            const std::string why = in->geterror();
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
    if (po.tolerance > 0)
        throw Error(ErrorKind::BadParameter, "bad_parameter", "tolerance needs the whole image");
    if (po.layout == Layout::Faces)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "layout=faces needs six images px nx py ny pz nz");
}

ProbeResult resultOf(Streamed s, const ProbeOptions& po) {
    Timings timings;
    timings.decodeMs = s.decodeMs;
    timings.projectMs = s.projectMs;
    ToleranceResult level;
    level.projection = std::move(s.projection);
    level.width = s.width;
    level.height = s.height;
    const IrradianceErrorReport errors = s.errors;
    return deriveFromProjection(level, s.choice, s.width, s.height, po, s.counts, timings,
                                [&] { return errors; });
}

}  // namespace

ProbeResult analyzeProbeFile(const std::string& path, const StreamOptions& options) {
    checkStreamable(options.probe);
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
    if (options.decode.raw != RawFloat::No || options.layout == Layout::Faces || options.tolerance > 0)
        return false;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    return spec.width > 0 && spec.height > 0 && spec.depth <= 1 &&
           std::uint64_t(spec.width) * std::uint64_t(spec.height) >= minTexels;
}

}  // namespace probe
