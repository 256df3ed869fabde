// The derived forms of a projection (frame, rotation, window, exposure, irradiance, matrices,
// stats) and the reports after the analysis's pass: the sun's, in the result's frame, and
// model=auto's choice (probe.h, derived_reports.h).
#include <chrono>
#include <glm/geometric.hpp>

#include "derived_reports.h"
#include "probe/elapsed.h"
#include "probe/irradiance.h"
#include "probe/probe.h"
#include "probe/sh_rotation.h"

namespace probe {

namespace {

using Clock = std::chrono::steady_clock;

glm::dvec3 unitOrZero(glm::dvec3 v) {
    const double len = glm::length(v);
    return len > 0 ? v / len : glm::dvec3(0.0);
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

}  // namespace

ProjectOptions projectOptionsFor(const ProbeOptions& options) {
    ProjectOptions p;
    p.order = options.order;
    p.precision = options.precision;
    return p;
}

ProbeResult deriveFromProjection(const Projection& p, LayoutChoice choice, int width, int height,
                                 const ProbeOptions& options, const PixelCounts& counts,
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

}  // namespace probe
