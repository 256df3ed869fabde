// The pipeline: every probe is a row-block source (image_sources.h) that one driver decodes,
// projects and derives from (block_analysis.h); the reports after the pass, with timings.
#include "probe/probe.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>

#include "block_analysis.h"
#include "derived_reports.h"
#include "image_input.h"
#include "image_sources.h"
#include "openexr.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/sh_rotation.h"
#include "probe/stream.h"
#include "probe/elapsed.h"

namespace probe {

namespace {

using Clock = std::chrono::steady_clock;

glm::dvec3 unitOrZero(glm::dvec3 v) {
    const double len = glm::length(v);
    return len > 0 ? v / len : glm::dvec3(0.0);
}

void checkOrder(int order) {
    if (order < 1 || order > 2)
        throw Error(ErrorKind::BadParameter, "bad_parameter", "order must be 1 or 2");
}

// The residual of sun=1 through the transforms the result's own coefficients went through:
// frame, rotation, the window's band factors, the normalisation.
RadianceSH likeTheResult(const RadianceSH& paper, const ProbeResult& r) {
    RadianceSH L = toFrame(paper, r.frame);
    if (r.rotateDegrees != 0.0) L = rotated(L, rotationAboutY(r.rotateDegrees));
    for (int l = 0; l <= L.order; ++l)
        for (int m = -l; m <= l; ++m) L.L[shIndex(l, m)] *= r.stats.windowFactors[l];
    return scaled(L, r.normalizationScale);
}

// E(n) of a result's lighting at a paper-frame normal: its coefficients, or its residual and
// sun, evaluated at the normal turned into the result's frame (and `rotate`), without the
// normalisation. What a renderer gets from the answer, compared with the probe's own E(n).
glm::dvec3 deliveredIrradiance(const ProbeResult& r, const glm::dmat3& rotation, glm::dvec3 paper) {
    const glm::dvec3 n = rotation * fromPaperFrame(paper, r.frame);
    const glm::dvec3 E =
        r.sun && r.sun->sun
            ? sunModelIrradiance(r.sun->residual, r.sun->sun->direction, r.sun->sun->irradiance, n)
            : evaluateIrradiance(r.radiance, n);
    return E / r.normalizationScale;
}

ChannelError deliveredError(const ProbeResult& r, const std::vector<glm::dvec3>& reference) {
    const glm::dmat3 rotation = rotationAboutY(r.rotateDegrees);
    return channelError(reference, modelErrorNormals(),
                        [&](glm::dvec3 n) { return deliveredIrradiance(r, rotation, n); });
}

// The analysis of a source; an OpenEXR file that OpenEXR fails on mid-way is read again by
// OpenImageIO, which decodes or refuses it with its own words.
ProbeResult analyzeBytes(std::span<const std::uint8_t> bytes, const ProbeOptions& options,
                         Clock::time_point t0) {
    Timings opening;
    try {
        const detail::RowBlockSource source = detail::openSource(bytes, options.decode);
        opening.decodeMs = msSince(t0);
        return detail::analyzeBlocks(source, options, opening);
    } catch (const detail::OpenExrFailure&) {
        const detail::RowBlockSource source = detail::openOiioSource(bytes, options.decode.limits);
        opening.decodeMs = msSince(t0);
        return detail::analyzeBlocks(source, options, opening);
    }
}

}  // namespace

ProjectOptions projectOptionsFor(const ProbeOptions& options) {
    ProjectOptions p;
    p.order = options.order;
    p.precision = options.precision;
    return p;
}

ProbeResult deriveFromProjection(const Projection& p, LayoutChoice choice, int width,
                                 int height, const ProbeOptions& options, const PixelCounts& counts,
                                 Timings timings,
                                 const std::function<IrradianceErrorReport()>& errorModel) {
    const auto t0 = Clock::now();
    ProbeResult r;
    r.layout = choice;
    r.width = width;
    r.height = height;
    if (choice.layout == Layout::Faces) r.width = r.height = height;
    r.order = options.order;
    r.frame = options.frame;
    r.radiance = toFrame(p.radiance, options.frame);
    r.rotateDegrees = options.rotateDegrees;
    r.precision = options.precision;
    const glm::dmat3 rotation = rotationAboutY(options.rotateDegrees);
    if (options.rotateDegrees != 0.0) r.radiance = rotated(r.radiance, rotation);
    const WindowResult windowed = applyWindow(r.radiance, options.window);
    r.radiance = windowed.radiance;
    r.exposure = autoExposure(r.radiance, options.exposureStatistic, options.exposureTarget);
    if (options.normalize) {
        r.normalizationScale = r.exposure.scale;
        r.radiance = scaled(r.radiance, r.normalizationScale);
    }
    r.irradiance = irradiance(r.radiance);
    r.matrices = irradianceMatrices(r.radiance);

    ProbeStats& s = r.stats;
    s.min = p.stats.min;
    s.max = p.stats.max;
    s.mean = p.stats.mean;
    s.counts = counts;
    s.solidAngleSum = p.stats.solidAngleSum;
    s.peakLuminance = p.stats.peakLuminance;
    s.peakDirection = rotation * fromPaperFrame(p.stats.peakDirection, options.frame);
    if (options.errorModel && errorModel) s.irradianceError = errorModel();
    s.window = options.window;
    s.windowFactors = windowed.factors;
    s.windowStrength = windowed.strength;
    s.minIrradianceBefore = windowed.minIrradianceBefore;
    s.minIrradianceAfter = windowed.minIrradianceAfter;
    if (r.order >= 1) {
        // The l = 1 band of luminance points toward the dominant light: (L11, L1-1, L10) ~ (x, y,
        // z).
        const glm::dvec3 lum(0.2126, 0.7152, 0.0722);
        s.dominantDirection = unitOrZero({glm::dot(r.radiance.L[shIndex(1, 1)], lum),
                                          glm::dot(r.radiance.L[shIndex(1, -1)], lum),
                                          glm::dot(r.radiance.L[shIndex(1, 0)], lum)});
    }
    timings.deriveMs = msSince(t0);
    r.timings = timings;
    return r;
}

SunReport detail::sunReportOf(const SunExtraction& e, const ProbeResult& r) {
    SunReport out;
    out.reason = e.reason;
    out.peakLuminance = e.peakLuminance;
    out.medianLuminance = e.medianLuminance;
    out.threshold = e.threshold;
    out.errors = e.errors;
    out.residual = likeTheResult(e.residual, r);
    out.residualIrradiance = irradiance(out.residual);
    out.residualMatrices = irradianceMatrices(out.residual);
    if (e.sun) {
        Sun sun = *e.sun;
        sun.direction = rotationAboutY(r.rotateDegrees) * fromPaperFrame(sun.direction, r.frame);
        sun.irradiance *= r.normalizationScale;
        out.sun = sun;
    }
    return out;
}

ProbeResult detail::chooseModelOf(const Projection& projection, const ProbeOptions& options,
                                  const DeriveModel& derive, const IrradianceReference& reference) {
    ProbeOptions first = options, second = options;
    first.autoModel = second.autoModel = false;
    first.order = 1;
    first.sun = false;
    first.errorModel = false;  // the same report as the order 2 result's (it has every order)
    second.order = 2;
    second.sun = true;
    Projection firstOrder = projection;
    firstOrder.radiance.order = 1;
    firstOrder.radiance.L.resize(std::size_t(coefficientCount(1)));
    ProbeResult one = derive(firstOrder, first);
    ProbeResult withSun = derive(projection, second);
    one.stats.irradianceError = withSun.stats.irradianceError;
    ProbeResult two = withSun;
    two.sun.reset();

    const auto t0 = Clock::now();
    const std::vector<glm::dvec3> E = reference.at(modelErrorNormals());
    ModelChoice m;
    m.maxError = options.maxError;
    m.normals = int(modelErrorNormals().size());
    m.referenceFactor = reference.factor();
    m.referenceWidth = reference.blocksAcross();
    m.referenceHeight = reference.blocksDown();
    m.referenceSplitBlocks = reference.splitBlocks();
    m.candidates.push_back({1, false, true, "", deliveredError(one, E)});
    m.candidates.push_back({2, false, true, "", deliveredError(two, E)});
    ModelCandidate sun{2, true, withSun.sun->sun.has_value(), "", {}};
    if (sun.available)
        sun.error = deliveredError(withSun, E);
    else
        sun.reason = withSun.sun->reason;
    m.candidates.push_back(sun);
    chooseModel(m);
    m.millis = msSince(t0);

    Timings timings = withSun.timings;
    timings.deriveMs += one.timings.deriveMs + m.millis;
    ProbeResult out = m.chosen == 0 ? std::move(one) : m.chosen == 1 ? std::move(two) : withSun;
    out.timings = timings;
    out.model = std::move(m);
    return out;
}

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
    const auto analyze = [&](bool oiioForExr) {
        std::array<detail::RowBlockSource, 6> sources;
        for (std::size_t f = 0; f < 6; ++f) {
            const auto format = detail::sniffFormat(faces[f]);
            const bool exr = format && format->format == detail::ImageFormat::OpenExr;
            sources[f] = oiioForExr && exr && options.decode.raw == RawFloat::No
                             ? detail::openOiioSource(faces[f], options.decode.limits)
                             : detail::openSource(faces[f], options.decode);
        }
        const detail::RowBlockSource strip = detail::facesSource(std::move(sources));
        Timings timings;
        timings.decodeMs = msSince(t0);
        return detail::analyzeBlocks(strip, options, timings, true);
    };
    try {
        return analyze(false);
    } catch (const detail::OpenExrFailure&) {
        return analyze(true);
    }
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
