// The whole pipeline of the library, in the order of DESIGN.md:
// bytes -> decode -> layout -> projection -> derived forms.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>

#include "probe/coefficients.h"
#include "probe/decode.h"
#include "probe/error_model.h"
#include "probe/exposure.h"
#include "probe/frame.h"
#include "probe/layout.h"
#include "probe/model_choice.h"
#include "probe/projection.h"
#include "probe/sun.h"
#include "probe/window.h"

namespace probe {

struct ProbeOptions {
    std::optional<Layout> layout;  // empty: auto, from the aspect ratio
    int order = 2;                 // 1 or 2 for the document; projection accepts 0..kMaxOrder
    Frame frame = Frame::ThreeJs;
    DecodeOptions decode;
    ExposureStatistic exposureStatistic = ExposureStatistic::Mean;  // for `exposure` (auto EV)
    double exposureTarget = kMiddleGrey;
    bool normalize = false;  // scale the coefficients by the auto exposure's 2^EV
    Window window = Window::None;  // `window`: per-band scaling against ringing (window.h)
    bool errorModel = true;        // compute stats.irradianceError (error_model.h)
    double rotateDegrees = 0.0;    // `rotate`: the environment turned about +Y of `frame` by
                                   // rotationAboutY (sh_rotation.h), applied to the coefficients
    bool sun = false;              // `sun`: extract the dominant light beside a residual SH (sun.h)
    // `precision`: the projection's sums in float lanes (default) or double lanes throughout
    // (projection.h); every path of analyzeProbe projects with it.
    SumPrecision precision = SumPrecision::Float;
    // `model=auto&max_error=E`: `order` and `sun` are chosen, the smallest of order 1, order 2
    // and order 2 + sun whose irradiance error is within maxError (model_choice.h).
    bool autoModel = false;
    double maxError = 0.05;
};

// The projection options of a request: its order and precision.
ProjectOptions projectOptionsFor(const ProbeOptions& options);

struct ProbeStats {
    glm::dvec3 min{0.0}, max{0.0}, mean{0.0};  // radiance per channel (mean solid-angle weighted)
    PixelCounts counts;                        // negative and non-finite texels found on decode
    glm::dvec3 dominantDirection{0.0};  // unit, in the result's frame: from the l = 1 band of luminance
    glm::dvec3 peakDirection{0.0};      // unit, in the result's frame (rotated with `rotate`):
                                        // the brightest texel
    double peakLuminance = 0.0;
    double solidAngleSum = 0.0;  // 4 pi up to round-off
    // The SH approximation's irradiance error, orders 0..4 (error_model.h).
    IrradianceErrorReport irradianceError;
    // The window applied (window.h): factors per band, min E(n) before and after.
    Window window = Window::None;
    std::array<double, kMaxOrder + 1> windowFactors{1, 1, 1, 1, 1};
    double windowStrength = 0.0;
    double minIrradianceBefore = 0.0, minIrradianceAfter = 0.0;
};

// `sun=1`: the extracted light and the residual SH in the result's frame, with `rotate`,
// the window and the normalisation applied as to the result's own coefficients.
struct SunReport {
    std::optional<Sun> sun;  // direction in `frame`; empty: no dominant light
    std::string reason;      // why none, or what was found
    double peakLuminance = 0.0, medianLuminance = 0.0, threshold = 0.0;
    RadianceSH residual;  // the probe with the sun's texels replaced by the sky around
    IrradianceSH residualIrradiance;
    IrradianceMatrices residualMatrices;
    SunModelErrors errors;  // SH only and sun + residual (only with a sun)
};

// The stages of one request, in milliseconds (the document's timings_ms; total is their sum). The
// library fills decode, project, derive; a server the rest: hash (SHA-256 of the body, the id: the
// time spent hashing it as it arrived), store (lookup before computing), json (document built).
struct Timings {
    double decodeMs = 0.0;
    double projectMs = 0.0;
    double deriveMs = 0.0;
    double hashMs = 0.0;
    double storeMs = 0.0;
    double jsonMs = 0.0;
    double totalMs() const { return decodeMs + projectMs + deriveMs + hashMs + storeMs + jsonMs; }
};

struct ProbeResult {
    LayoutChoice layout{Layout::Equirect, false};
    int width = 0, height = 0;  // of the input (of one face for `faces`)
    int order = 2;
    Frame frame = Frame::ThreeJs;
    double rotateDegrees = 0.0;  // the `rotate` applied to everything below in `frame`
    SumPrecision precision = SumPrecision::Float;  // the projection's sums (`precision`)
    RadianceSH radiance;        // in `frame`
    IrradianceSH irradiance;    // in `frame`
    IrradianceMatrices matrices;  // in `frame`
    ProbeStats stats;
    AutoExposure exposure;         // of the coefficients before any normalisation
    double normalizationScale = 1.0;  // applied to radiance, irradiance and matrices
    std::optional<SunReport> sun;     // only when asked (`sun=1`), or chosen by model=auto
    std::optional<ModelChoice> model;  // only with model=auto: the candidates and the choice
    Timings timings;
};

// One image file's bytes. Throws Error (see decode.h and chooseLayout).
ProbeResult analyzeProbe(std::span<const std::uint8_t> bytes, const ProbeOptions& options);
// Six face files in the order px nx py ny pz nz (options.layout ignored: `faces`).
ProbeResult analyzeFaces(const std::array<std::span<const std::uint8_t>, 6>& faces,
                         const ProbeOptions& options);
// An image already decoded (tests, benchmarks).
ProbeResult analyzeImage(const Image& image, const ProbeOptions& options);

// The derived forms and stats from a projection already made (the pipeline after `project`;
// streaming decoders call it): frame, window, exposure, irradiance, matrices, stats; the error
// model from `errorModel` when options.errorModel. width, height: of the projected input.
ProbeResult deriveFromProjection(const Projection& projection, LayoutChoice choice, int width,
                                 int height, const ProbeOptions& options, const PixelCounts& counts,
                                 Timings timings,
                                 const std::function<IrradianceErrorReport()>& errorModel);

// Six equal square faces px nx py ny pz nz side by side as a 6:1 strip.
// Throws Error(Unusable, "wrong_shape") unless all are square and of one size.
Image assembleFaces(const std::array<const Image*, 6>& faces);

}  // namespace probe
