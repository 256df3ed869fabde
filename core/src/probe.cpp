// The library's entry points: every probe is a row-block source (image_sources.h) that one
// driver decodes, projects and derives from (block_analysis.h), with timings.
#include "probe/probe.h"

#include <chrono>
#include <cstring>

#include "block_analysis.h"
#include "image_sources.h"
#include "probe/elapsed.h"
#include "probe/error.h"

namespace probe {

namespace {

using Clock = std::chrono::steady_clock;

void checkOrder(int order) {
    if (order < 1 || order > 2)
        throw Error(ErrorKind::BadParameter, "bad_parameter", "order must be 1 or 2");
}

// The analysis of the bytes' source (an OpenEXR file that OpenEXR fails on mid-way: again, by
// OpenImageIO).
ProbeResult analyzeBytes(std::span<const std::uint8_t> bytes, const ProbeOptions& options,
                         Clock::time_point t0) {
    return detail::withOpenExrFallback(options.decode, [&](const DecodeOptions& decode) {
        const detail::RowBlockSource source = detail::openSource(bytes, decode);
        Timings opening;
        opening.decodeMs = msSince(t0);
        return detail::analyzeBlocks(source, options, opening);
    });
}

}  // namespace

ProbeResult analyzeImage(const Image& image, const ProbeOptions& options) {
    checkOrder(options.order);
    return detail::analyzeBlocks(detail::imageSource(image), options, {});
}

ProbeResult analyzeProbe(std::span<const std::uint8_t> bytes, const ProbeOptions& options) {
    checkOrder(options.order);
    if (options.layout == Layout::Faces)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "layout=faces needs six images px nx py ny pz nz");
    return analyzeBytes(bytes, options, Clock::now());
}

ProbeResult analyzeFaces(const std::array<std::span<const std::uint8_t>, 6>& faces,
                         const ProbeOptions& options) {
    checkOrder(options.order);
    const auto t0 = Clock::now();
    // An OpenEXR face that OpenEXR fails on mid-way: every OpenEXR face read by OpenImageIO.
    return detail::withOpenExrFallback(options.decode, [&](const DecodeOptions& decode) {
        std::array<detail::RowBlockSource, 6> sources;
        for (std::size_t f = 0; f < 6; ++f) sources[f] = detail::openSource(faces[f], decode);
        const detail::RowBlockSource strip = detail::facesSource(std::move(sources));
        Timings timings;
        timings.decodeMs = msSince(t0);
        return detail::analyzeBlocks(strip, options, timings, true);
    });
}

Image assembleFaces(const std::array<const Image*, 6>& faces) {
    static const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    const int F = faces[0]->width;
    for (int f = 0; f < 6; ++f) {
        const Image& im = *faces[f];
        if (im.width != im.height || im.width != F || F <= 0)
            throw Error(ErrorKind::Unusable, "wrong_shape",
                        std::string("cube faces must be square and of one size: face ") + names[f] +
                            " is " + std::to_string(im.width) + "x" + std::to_string(im.height) +
                            ", face px is " + std::to_string(F) + "x" +
                            std::to_string(faces[0]->height));
    }
    Image strip(6 * F, F);
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < F; ++y)
            std::memcpy(strip.texel(f * F, y), faces[f]->row(y), sizeof(float) * 3 * F);
    return strip;
}

}  // namespace probe
