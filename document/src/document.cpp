#include "probe/document.h"

#include <cmath>
#include <vector>
#include <numbers>

#include <glm/gtc/type_ptr.hpp>

#include "probe/sh_rotation.h"
#include "json_vector.h"

namespace probe {

namespace {

using nlohmann::json;

using detail::vec3;

json coefficientArray(const std::vector<glm::dvec3>& c) {
    json a = json::array();
    for (const auto& v : c) a.push_back(vec3(v));
    return a;
}

json matrix(const glm::dmat4& m) {
    json a = json::array();
    const double* p = glm::value_ptr(m);  // column-major, as gl.uniformMatrix4fv(loc, false, m)
    for (int i = 0; i < 16; ++i) a.push_back(p[i]);
    return a;
}

// The error model and window blocks of `stats` (core/error_model.h, window.h).
json errorModel(const ProbeStats& s) {
    const IrradianceErrorReport& e = s.irradianceError;
    json byOrder = json::array();
    for (int o = 0; o <= kMaxOrder; ++o)
        byOrder.push_back({{"order", o}, {"mean", e.byOrder[o].mean}, {"max", e.byOrder[o].max}});
    return {
        {"order_1", {{"mean", e.byOrder[1].mean}, {"max", e.byOrder[1].max}}},
        {"order_2", {{"mean", e.byOrder[2].mean}, {"max", e.byOrder[2].max}}},
        {"by_order", byOrder},
        {"normals", e.normals},
        {"reference", std::to_string(e.referenceWidth) + "x" + std::to_string(e.referenceHeight)},
        {"relative_to", "mean brute-force irradiance (luminance) over the normals"},
        {"ms", e.millis},
    };
}

json windowBlock(const ProbeStats& s) {
    json factors = json::array();
    for (double f : s.windowFactors) factors.push_back(f);
    return {{"name", std::string(windowName(s.window))},
            {"factors", factors},
            {"strength", s.windowStrength},
            {"min_irradiance_before", s.minIrradianceBefore},
            {"min_irradiance_after", s.minIrradianceAfter}};
}

json stats(const ProbeStats& s) {
    const double fourPi = 4 * std::numbers::pi;
    json out = {
        {"min", vec3(s.min)},
        {"max", vec3(s.max)},
        {"mean", vec3(s.mean)},
        {"negative_pixels", s.counts.negative},
        {"nonfinite_pixels", s.counts.nonfinite},
        {"dominant_direction", vec3(s.dominantDirection)},
        {"peak_direction", vec3(s.peakDirection)},
        {"peak_luminance", s.peakLuminance},
        {"solid_angle_sum", s.solidAngleSum},
        {"solid_angle_error", std::abs(s.solidAngleSum - fourPi) / fourPi},
    };
    if (s.irradianceError.normals > 0) out["irradiance_error"] = errorModel(s);
    out["window"] = windowBlock(s);
    return out;
}

// The `rotate` applied: R as rows, and what it means for the lighting.
json rotationBlock(double degrees) {
    const glm::dmat3 R = rotationAboutY(degrees);
    json rows = json::array();
    for (int row = 0; row < 3; ++row) rows.push_back(vec3({R[0][row], R[1][row], R[2][row]}));
    return {{"degrees", degrees},
            {"axis", "+Y"},
            {"matrix", rows},
            {"convention",
             "R = three.js Matrix4.makeRotationY(degrees * pi / 180); E_rot(n) = E(R^-1 n)"}};
}

json errorStat(const ErrorStat& e) { return {{"mean", e.mean}, {"max", e.max}}; }

// `sun` (or null), `residual`, and the extraction's figures for `stats.sun`.
json sunBlock(const SunReport& s) {
    if (!s.sun) return nullptr;
    return {{"direction", vec3(s.sun->direction)},
            {"irradiance", vec3(s.sun->irradiance)},
            {"solid_angle", s.sun->solidAngle},
            {"angular_radius_deg", s.sun->angularRadiusDeg},
            {"texels", s.sun->texels}};
}

json residualBlock(const SunReport& s) {
    const IrradianceMatrices& m = s.residualMatrices;
    return {{"coefficients", coefficientArray(s.residual.L)},
            {"irradiance", coefficientArray(s.residualIrradiance.E)},
            {"matrices", {{"r", matrix(m.r)}, {"g", matrix(m.g)}, {"b", matrix(m.b)}}}};
}

json sunStats(const SunReport& s) {
    json out = {
        {"found", s.sun.has_value()},
        {"reason", s.reason},
        {"peak_luminance", s.peakLuminance},
        {"median_luminance", s.medianLuminance},
        {"threshold", s.threshold},
        {"criteria",
         {{"peak_over_median_min", kSunPeakOverMedian},
          {"threshold_of_peak", kSunThresholdOfPeak},
          {"threshold_over_median", kSunThresholdOverMedian},
          {"max_solid_angle", kSunMaxSolidAngle},
          {"min_share_of_irradiance_toward_it", kSunMinShare}}},
    };
    if (s.sun)
        out["errors"] = {
            {"sh_only", errorStat(s.errors.shOnly)},
            {"sun_plus_residual", errorStat(s.errors.sunPlusResidual)},
            {"normals", s.errors.normals},
            {"relative_to", "mean brute-force irradiance (luminance) over the normals"}};
    return out;
}

// model=auto: the choice, each candidate's error and what the error is measured against.
json candidateBlock(const ModelCandidate& c) {
    json out = {{"order", c.order}, {"sun", c.sun}, {"available", c.available}};
    if (c.available) {
        out["irradiance_error"] = c.error.worst;
        out["by_channel"] = vec3(c.error.byChannel);
    } else {
        out["irradiance_error"] = nullptr;
        out["reason"] = c.reason;
    }
    return out;
}

json modelBlock(const ModelChoice& m) {
    json candidates = json::array();
    for (const ModelCandidate& c : m.candidates) candidates.push_back(candidateBlock(c));
    const ModelCandidate& chosen = m.candidates[std::size_t(m.chosen)];
    return {
        {"chosen",
         {{"order", chosen.order}, {"sun", chosen.sun}, {"irradiance_error", chosen.error.worst}}},
        {"max_error", m.maxError},
        {"met", m.met},
        {"when_missed", "no candidate within max_error: the most accurate one is chosen"},
        {"candidates", candidates},
        {"irradiance_error",
         "max over the normals of |E_model(n) - E_reference(n)| / mean E_reference, per channel "
         "R G B (by_channel); irradiance_error is the worst channel"},
        {"normals", m.normals},
        {"reference",
         {{"method",
           "brute force over blocks of texels, each block as its per-channel vector sum of "
           "L omega d (exact where the normal's horizon misses the block); a block holding more "
           "than split_share of a channel's energy is cut into quarters until each piece's "
           "share, times its size in blocks, is within it"},
          {"blocks", std::to_string(m.referenceWidth) + "x" + std::to_string(m.referenceHeight)},
          {"block_texels", m.referenceFactor},
          {"split_share", kReferenceSplitShare},
          {"blocks_cut", m.referenceSplitBlocks},
          {"within_of_full_resolution", kReferenceBound}}},
        {"ms", m.millis},
    };
}

// The fields every document has, in the contract's order.
json documentFields(const ProbeResult& r, const std::string& id) {
    const Timings& t = r.timings;
    return {
        {"id", id},
        {"layout", std::string(layoutName(r.layout.layout))},
        {"layout_guessed", r.layout.guessed},
        {"width", r.width},
        {"height", r.height},
        {"order", r.order},
        {"frame", std::string(frameName(r.frame))},
        {"basis", "real SH without Condon-Shortley phase, k = l*l + l + m (Ramamoorthi-Hanrahan)"},
        {"coefficients", coefficientArray(r.radiance.L)},
        {"irradiance", coefficientArray(r.irradiance.E)},
        {"matrices",
         {{"r", matrix(r.matrices.r)}, {"g", matrix(r.matrices.g)}, {"b", matrix(r.matrices.b)}}},
        {"stats", stats(r.stats)},
        {"exposure",
         {{"statistic", std::string(exposureStatisticName(r.exposure.statistic))},
          {"target", r.exposure.target},
          {"value", r.exposure.value},
          {"ev", r.exposure.ev},
          {"normalized", r.normalizationScale != 1.0},
          {"normalization_scale", r.normalizationScale}}},
        {"timings_ms",
         {{"decode", t.decodeMs}, {"project", t.projectMs}, {"derive", t.deriveMs},
          {"hash", t.hashMs}, {"store", t.storeMs}, {"json", t.jsonMs}, {"total", t.totalMs()}}},
    };
}

}  // namespace

json probeDocument(const ProbeResult& r, const std::string& id) {
    json doc = documentFields(r, id);
    if (r.rotateDegrees != 0.0) doc["rotation"] = rotationBlock(r.rotateDegrees);
    // Only when asked for: a default document stays what it was (no field: float).
    if (r.precision != SumPrecision::Float)
        doc["precision"] = std::string(precisionName(r.precision));
    if (r.sun) {
        doc["sun"] = sunBlock(*r.sun);
        doc["residual"] = residualBlock(*r.sun);
        doc["stats"]["sun"] = sunStats(*r.sun);
    }
    if (r.model) doc["model"] = modelBlock(*r.model);
    return doc;
}

json errorDocument(const std::string& code, const std::string& message) {
    return {{"error", {{"code", code}, {"message", message}}}};
}

}  // namespace probe
