// The probe's dominant light (a sun) taken out as a directional light, the rest left as SH.
//
// An order-2 SH smears a sun into a broad lobe and cannot cast a shadow; renderers therefore
// want the sun as a light and the rest as SH. Method, in the probe's own texels (any layout):
//  1. Detection. P = the peak texel's luminance (Rec. 709), M = the median luminance of the
//     texels that see a direction. A sun needs P >= kSunPeakOverMedian M; otherwise none.
//  2. Region. The texels connected to the peak texel whose luminance is >= T, with
//     T = max(kSunThresholdOfPeak P, kSunThresholdOverMedian M) (threshold around the peak).
//     Texels are neighbours when they touch in the image (8-neighbourhood, equirect rows
//     wrapping) or when one sees a direction within about a texel of the other's (cube
//     seams). While the region covers more than kSunMaxSolidAngle steradians, T doubles (up
//     to P/2): a hazy sun's glow stays above the first T over a wide area. A region still that
//     large is not compact: no sun. The region is then grown by one ring of neighbours, which
//     holds the texels the sun's rim covers only in part.
//  3. Inpainting. Each region texel gets the sky around it: the inverse-square angular
//     distance weighted mean (Shepard) of the ring of neighbours just outside the region.
//     The sun is the difference dL_i = L_i - L_sky,i over the region.
//  4. The light: direction d = the luminance-weighted centroid of the region's directions,
//     normalise(sum lum(dL_i) dOmega_i w_i); irradiance = sum dL_i dOmega_i max(d.w_i, 0),
//     what a surface facing d receives from it. A light whose luminance irradiance is below
//     kSunMinShare of the full probe's E(d) is not dominant: no sun. A channel of the
//     irradiance that comes out negative (the sky around outshines it there) is set to 0.
//  5. Residual: the SH of the inpainted probe, L_lm - sum dL_i Y_lm(w_i) dOmega_i (exact: the
//     projection is linear in the texels).
// The error of both models (SH only, and sun + residual SH) against the full probe's
// brute-force irradiance at the error model's 64 equal-area normals (error_model.h): the
// reference is the box-filtered copy of irradiance_error with the region's texels taken at
// full resolution, errors of luminance relative to the mean reference irradiance.
#pragma once

#include <glm/vec3.hpp>
#include <optional>
#include <string>

#include "probe/coefficients.h"
#include "probe/error_model.h"
#include "probe/image.h"
#include "probe/layout.h"

namespace probe {

constexpr double kSunPeakOverMedian = 100.0;
constexpr double kSunThresholdOfPeak = 0.05;
constexpr double kSunThresholdOverMedian = 20.0;
constexpr double kSunMaxSolidAngle = 0.05;  // sr: a cap of 7.3 degrees half-angle
constexpr double kSunMinShare = 0.03;

struct Sun {
    glm::dvec3 direction{0.0};      // unit, toward the light, paper frame
    glm::dvec3 irradiance{0.0};     // RGB, on a surface facing it
    double solidAngle = 0.0;        // of the replaced region (steradians)
    double angularRadiusDeg = 0.0;  // of the cap with that solid angle
    int texels = 0;                 // replaced (the region and its ring)
};

struct SunModelErrors {
    ErrorStat shOnly;           // the full probe's order-2 SH
    ErrorStat sunPlusResidual;  // residual order-2 SH + the directional light
    int normals = 0;
};

struct SunExtraction {
    std::optional<Sun> sun;  // empty: no dominant light (see reason)
    std::string reason;      // why there is none, or what was found
    double peakLuminance = 0.0, medianLuminance = 0.0, threshold = 0.0;
    RadianceSH residual;    // paper frame; the full probe's SH when there is no sun
    SunModelErrors errors;  // only with a sun
};

// `full`: the probe's radiance SH in the paper frame (order 1 or 2), as projected from `image`.
// layout Faces is read as the strip it is assembled into.
SunExtraction extractSun(const Image& image, Layout layout, const RadianceSH& full);

// E(n) of the model sun + residual: residual E(n) + irradiance max(n.d, 0) (any frame, both
// given in it).
glm::dvec3 sunModelIrradiance(const RadianceSH& residual, glm::dvec3 direction,
                              glm::dvec3 irradiance, glm::dvec3 n);

}  // namespace probe
