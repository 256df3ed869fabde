// The pipeline: decode -> layout -> projection -> derived forms, with timings.
#include "probe/probe.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>

#include "image_input.h"
#include "openexr_blocks.h"
#include "pfm.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/sh_rotation.h"
#include "probe/stream.h"
#include "radiance_analysis.h"
#include "streamed_analysis.h"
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

SunReport sunReport(const Image& image, Layout layout, const RadianceSH& paper,
                    const ProbeResult& r) {
    const SunExtraction e = extractSun(image, layout, paper);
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

ProbeResult deriveAutoModel(const Image& image, LayoutChoice choice, const ProbeOptions& options,
                            const PixelCounts& counts, const Timings& timings);

// Projection and derived forms of an image whose layout is chosen (model=auto: of its choice).
ProbeResult derive(const Image& image, LayoutChoice choice, const ProbeOptions& options,
                   const PixelCounts& counts, Timings timings) {
    if (options.autoModel) return deriveAutoModel(image, choice, options, counts, timings);
    auto t0 = Clock::now();
    const Layout projected = choice.layout == Layout::Faces ? Layout::Strip : choice.layout;
    const Projection projection = project(image, projected, projectOptionsFor(options));
    timings.projectMs = msSince(t0);
    ProbeResult r =
        deriveFromProjection(projection, choice, image.width, image.height, options, counts,
                             timings, [&] { return irradianceErrors(image, projected); });
    if (options.sun) {
        const auto t1 = Clock::now();
        RadianceSH paper = projection.radiance;
        paper.order = options.order;
        paper.L.resize(std::size_t(coefficientCount(options.order)));
        r.sun = sunReport(image, projected, paper, r);
        r.timings.deriveMs += msSince(t1);
    }
    return r;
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

// model=auto: the order 1 result, and the order 2 one with the sun; each candidate's error
// against the reference; the chosen one's result (the answer of that order and sun), with
// the choice beside it.
ProbeResult deriveAutoModel(const Image& image, LayoutChoice choice, const ProbeOptions& options,
                            const PixelCounts& counts, const Timings& timings) {
    ProbeOptions first = options, second = options;
    first.autoModel = second.autoModel = false;
    first.order = 1;
    first.sun = false;
    first.errorModel = false;  // the same report as the order 2 result's (it has every order)
    second.order = 2;
    second.sun = true;
    ProbeResult one = derive(image, choice, first, counts, timings);
    ProbeResult withSun = derive(image, choice, second, counts, timings);
    one.stats.irradianceError = withSun.stats.irradianceError;
    ProbeResult two = withSun;
    two.sun.reset();

    const auto t0 = Clock::now();
    const Layout shape = choice.layout == Layout::Faces ? Layout::Strip : choice.layout;
    const IrradianceReference reference(image, shape);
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

    Timings both = timings;
    both.projectMs = one.timings.projectMs + withSun.timings.projectMs;
    both.deriveMs = one.timings.deriveMs + withSun.timings.deriveMs + m.millis;
    ProbeResult out = m.chosen == 0 ? std::move(one) : m.chosen == 1 ? std::move(two) : withSun;
    out.timings = both;
    out.model = std::move(m);
    return out;
}

// analyzeProbe by our reader of the file's format, fused (nullopt: none takes it).
std::optional<ProbeResult> analyzeWithOurReaders(std::span<const std::uint8_t> bytes,
                                                 const ProbeOptions& options, Clock::time_point t0) {
    const std::optional<detail::FormatInfo> format = detail::sniffFormat(bytes);
    if (!format) return std::nullopt;
    switch (format->format) {
        case detail::ImageFormat::Radiance:
            if (options.decode.radiance == RadianceReader::Fast)
                return detail::analyzeRadiance(bytes, options);
            break;
        case detail::ImageFormat::OpenExr:
            if (options.decode.openexr == OpenExrReader::Fast) {
                detail::walkExrHeader(bytes, options.decode.limits);
                Timings opening;
                opening.decodeMs = msSince(t0);
                return detail::analyzeOpenExr(bytes, options, opening);
            }
            break;
        case detail::ImageFormat::Pfm:
            if (options.decode.pfm == PfmReader::Fast) return detail::analyzePfm(bytes, options);
            break;
        default:
            break;
    }
    return std::nullopt;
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

ProbeResult analyzeImage(const Image& image, const ProbeOptions& options) {
    checkOrder(options.order);
    const LayoutChoice choice = chooseLayout(options.layout, image.width, image.height);
    return derive(image, choice, options, {}, {});
}

ProbeResult analyzeProbe(std::span<const std::uint8_t> bytes, const ProbeOptions& options) {
    checkOrder(options.order);
    if (options.layout == Layout::Faces)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "layout=faces needs six images px nx py ny pz nz");
    const auto t0 = Clock::now();
    Decoded d;
    // Radiance, OpenEXR and PFM files decode and project together by row blocks
    // (radiance_analysis.h, openexr_blocks.h, pfm.h); those our readers do not take go to
    // OpenImageIO below. sun=1 reads the decoded texels around the sun, model=auto those and
    // its reference over every texel: they decode the whole image (our readers first, too).
    const bool fused = !options.sun && !options.autoModel;
    if (options.decode.raw == RawFloat::No && fused) {
        if (std::optional<ProbeResult> r = analyzeWithOurReaders(bytes, options, t0)) return *r;
        // One open of the bytes; large images are projected while they decode (stream.h):
        // bounded memory, the same result.
        detail::OpenedImage opened = detail::openImage(bytes, options.decode.limits);
        const detail::OiioSpec& spec = opened.input->spec();
        if (std::uint64_t(std::max(spec.width, 0)) * std::uint64_t(std::max(spec.height, 0)) >=
            kStreamingTexels) {
            StreamOptions so;
            so.probe = options;
            return detail::analyzeOpened(opened, so);
        }
        d = detail::decodeOpened(opened, options.decode);
    } else {
        d = decodeImage(bytes, options.decode);
    }
    Timings timings;
    timings.decodeMs = msSince(t0);
    const LayoutChoice choice = chooseLayout(options.layout, d.image.width, d.image.height);
    return derive(d.image, choice, options, d.counts, timings);
}

ProbeResult analyzeFaces(const std::array<std::span<const std::uint8_t>, 6>& faces,
                         const ProbeOptions& options) {
    checkOrder(options.order);
    const auto t0 = Clock::now();
    std::array<Decoded, 6> decoded;
    PixelCounts counts;
    for (int f = 0; f < 6; ++f) {
        decoded[f] = decodeImage(faces[f], options.decode);
        counts.negative += decoded[f].counts.negative;
        counts.nonfinite += decoded[f].counts.nonfinite;
    }
    const Image strip = assembleFaces({&decoded[0].image, &decoded[1].image, &decoded[2].image,
                                       &decoded[3].image, &decoded[4].image, &decoded[5].image});
    Timings timings;
    timings.decodeMs = msSince(t0);
    return derive(strip, {Layout::Faces, false}, options, counts, timings);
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
