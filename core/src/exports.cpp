#include "probe/exports.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>

#include "probe/irradiance.h"
#include "probe/sh.h"

namespace probe {

namespace {

using std::numbers::pi;

// The first nine coefficients (l <= 2) of `L`, zero where its order stops short.
ExportCoefficients firstNine(const RadianceSH& L) {
    ExportCoefficients out{};
    for (int k = 0; k < kExportCoefficients && k < coefficientCount(L.order); ++k) out[k] = L.L[k];
    return out;
}

// Y_k(Sx x, Sy y, Sz z) = sign_k Y_k(x, y, z) for a diagonal reflection S: the sign of the
// monomial each l <= 2 basis function is built from (1, y, z, x, xy, yz, 3z^2-1, xz, x^2-y^2).
// The coefficients of d -> f(S d) are then sign_k L_k.
double reflectionSign(int k, glm::dvec3 s) {
    switch (k) {
        case 1: return s.y;
        case 2: return s.z;
        case 3: return s.x;
        case 4: return s.x * s.y;
        case 5: return s.y * s.z;
        case 7: return s.x * s.z;
        default: return 1.0;  // k = 0, 6, 8
    }
}

ExportCoefficients reflect(const ExportCoefficients& c, glm::dvec3 s) {
    ExportCoefficients out{};
    for (int k = 0; k < kExportCoefficients; ++k) out[k] = reflectionSign(k, s) * c[k];
    return out;
}

// Condon-Shortley phase (-1)^m: Y_lm^CS = condonShortley(k) Y_lm (our basis).
double condonShortley(int k) { return (k == 1 || k == 3 || k == 5 || k == 7) ? -1.0 : 1.0; }

int bandOf(int k) { return k == 0 ? 0 : (k < 4 ? 1 : 2); }

// Axis signs of the maps from the paper frame (frame.h, exports.h).
constexpr glm::dvec3 kPaperToThreeJs{-1.0, 1.0, 1.0};
constexpr glm::dvec3 kPaperToUnity{-1.0, 1.0, -1.0};

}  // namespace

RadianceSH paperRadiance(const ProbeResult& result) { return toFrame(result.radiance, result.frame); }

glm::dvec3 threeJsFromPaper(glm::dvec3 d) { return d * kPaperToThreeJs; }
glm::dvec3 gltfFromPaper(glm::dvec3 d) { return threeJsFromPaper(d); }
glm::dvec3 unityFromPaper(glm::dvec3 d) { return d * kPaperToUnity; }
glm::dvec3 babylonFromPaper(glm::dvec3 d) { return d; }
glm::dvec3 filamentFromPaper(glm::dvec3 d) { return threeJsFromPaper(d); }

ThreeJsExport threeJsExport(const RadianceSH& paper) {
    return {reflect(firstNine(paper), kPaperToThreeJs)};
}

GltfExport gltfExport(const RadianceSH& paper) {
    const ExportCoefficients L = firstNine(paper);  // babylon = paper (exports.h)
    GltfExport out;
    for (int k = 0; k < kExportCoefficients; ++k)
        out.irradianceCoefficients[k] = cosineLobe(bandOf(k)) * condonShortley(k) * L[k];
    return out;
}

// Sloan, "Stupid Spherical Harmonics (SH) Tricks", Appendix A10 (SetSHEMapConstants), which
// Unity follows: with the raw CS-phase radiance coefficients U_k,
//   SHA = (-C1 U3, -C1 U1, C1 U2, C0 U0 - C3 U6),  SHB = (C2 U4, -C2 U5, 3 C3 U6, -C2 U7),
//   SHC = C4 U8,
// where C0 = 1/(2 sqrt pi), C1 = sqrt 3/(3 sqrt pi), C2 = sqrt 15/(8 sqrt pi),
// C3 = sqrt 5/(16 sqrt pi), C4 = C2/2: each is (A_l/pi) times the constant of its basis
// polynomial, so ShadeSH9 = (1/pi) sum_k A_l U_k Y_k^CS(n) = E(n)/pi.
UnityExport unityExport(const RadianceSH& paper) {
    const ExportCoefficients L = reflect(firstNine(paper), kPaperToUnity);
    UnityExport out;
    for (int k = 0; k < kExportCoefficients; ++k) out.sphericalHarmonicsL2[k] = condonShortley(k) * L[k];
    const ExportCoefficients& U = out.sphericalHarmonicsL2;

    const double a1 = cosineLobe(1) / pi, a2 = cosineLobe(2) / pi;  // A0/pi = 1
    const double C0 = shNormalization(0, 0);
    const double C1 = a1 * shNormalization(1, 1);          // Y11 = K11 x
    const double C2 = a2 * shNormalization(2, 2) * 3.0 * 2.0;  // Y2-2 = 2 (3 K22) xy
    const double C3 = a2 * shNormalization(2, 0) / 2.0;    // Y20 = (K20/2)(3z^2 - 1)
    const double C4 = C2 / 2.0;                            // Y22 = (3 K22)(x^2 - y^2)

    glm::dvec4* sha[3] = {&out.SHAr, &out.SHAg, &out.SHAb};
    glm::dvec4* shb[3] = {&out.SHBr, &out.SHBg, &out.SHBb};
    for (int c = 0; c < 3; ++c) {
        *sha[c] = {-C1 * U[3][c], -C1 * U[1][c], C1 * U[2][c], C0 * U[0][c] - C3 * U[6][c]};
        *shb[c] = {C2 * U[4][c], -C2 * U[5][c], 3.0 * C3 * U[6][c], -C2 * U[7][c]};
    }
    out.SHC = {C4 * U[8].x, C4 * U[8].y, C4 * U[8].z, 1.0};
    return out;
}

// The constants of the basis polynomials (1, y, z, x, xy, yz, 3z^2 - 1, xz, x^2 - y^2) that
// Filament's shader leaves out: Y_1m = K_11 (y, z, x), Y_2-2 = 2 (3 K_22) xy (and yz, xz),
// Y_20 = (K_20 / 2)(3z^2 - 1), Y_22 = (3 K_22)(x^2 - y^2).
double filamentShScale(int k) {
    const int l = bandOf(k);
    double c = shNormalization(0, 0);
    if (l == 1) c = shNormalization(1, 1);
    else if (k == 6) c = shNormalization(2, 0) / 2.0;
    else if (k == 8) c = shNormalization(2, 2) * 3.0;
    else if (l == 2) c = shNormalization(2, 2) * 3.0 * 2.0;
    return cosineLobe(l) / pi * c;
}

FilamentExport filamentExport(const RadianceSH& paper) {
    const ExportCoefficients L = reflect(firstNine(paper), kPaperToThreeJs);  // filament = threejs
    FilamentExport out;
    for (int k = 0; k < kExportCoefficients; ++k) {
        out.irradiance[k] = filamentShScale(k) * L[k];
        out.radiance[k] = condonShortley(k) * L[k];
    }
    return out;
}

GlslExport glslExport(const RadianceSH& paper, Frame frame) {
    return {frame, paper.order, irradianceMatrices(toFrame(paper, frame)), std::nullopt};
}

GlslExport glslExport(const RadianceSH& paper, Frame frame, const SunLight& sunPaper) {
    GlslExport out = glslExport(paper, frame);
    out.sun = SunLight{fromPaperFrame(sunPaper.direction, frame), sunPaper.irradiance};
    return out;
}

ColourIntensity colourIntensity(glm::dvec3 value) {
    const double peak = std::max({value.x, value.y, value.z});
    if (!(peak > 0)) return {glm::dvec3(1.0), 0.0};
    return {value / peak, peak};
}

ThreeJsSunExport threeJsSunExport(const SunLight& paper) {
    return {threeJsFromPaper(paper.direction), colourIntensity(paper.irradiance)};
}

// The shortest rotation taking +Z to the unit vector d: axis z x d, angle acos(d.z).
static glm::dvec4 rotationFromZ(glm::dvec3 d) {
    const glm::dvec3 axis(-d.y, d.x, 0.0);  // (0, 0, 1) x d
    const double w = 1.0 + d.z;
    if (w < 1e-12) return {1.0, 0.0, 0.0, 0.0};  // d = -Z: half a turn about +X
    const glm::dvec4 q(axis, w);
    return q / glm::length(q);
}

GltfSunExport gltfSunExport(const SunLight& paper) {
    const glm::dvec3 d = gltfFromPaper(paper.direction);
    return {d, rotationFromZ(d), colourIntensity(paper.irradiance)};
}

UnitySunExport unitySunExport(const SunLight& paper) {
    const glm::dvec3 d = unityFromPaper(paper.direction);
    return {d, -d, colourIntensity(paper.irradiance / pi)};
}

FilamentSunExport filamentSunExport(const SunLight& paper) {
    const glm::dvec3 toward = filamentFromPaper(paper.direction);
    return {toward, -toward, colourIntensity(paper.irradiance)};
}

}  // namespace probe
