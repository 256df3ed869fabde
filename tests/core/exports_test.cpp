// core/exports.h: each export evaluated with its target tool's own formula, written out here
// from that tool's source or documentation (not from our code), against our E(n).
#include "probe/exports.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "export_support.h"
#include "probe/irradiance.h"

namespace probe {
namespace {

using std::numbers::pi;
using testing::analyze;
using testing::colourfulEquirect;
using testing::normals26;
using testing::RelativeError;

// three.js r187 SphericalHarmonics3.getIrradianceAt, constants as in its source.
glm::dvec3 threeGetIrradianceAt(const ExportCoefficients& c, glm::dvec3 n) {
    const double x = n.x, y = n.y, z = n.z;
    return c[0] * 0.886227 + c[1] * (2.0 * 0.511664 * y) + c[2] * (2.0 * 0.511664 * z) +
           c[3] * (2.0 * 0.511664 * x) + c[4] * (2.0 * 0.429043 * x * y) +
           c[5] * (2.0 * 0.429043 * y * z) + c[6] * (0.743125 * z * z - 0.247708) +
           c[7] * (2.0 * 0.429043 * x * z) + c[8] * (0.429043 * (x * x - y * y));
}

// UnityCG.cginc: ShadeSH9(half4(n, 1)) = SHEvalLinearL0L1 + SHEvalLinearL2 (linear colour space).
glm::dvec3 shadeSH9(const UnityExport& u, glm::dvec3 n) {
    const glm::dvec4 N(n, 1.0);
    const glm::dvec4 vB(n.x * n.y, n.y * n.z, n.z * n.z, n.z * n.x);  // normal.xyzz * normal.yzzx
    const double vC = n.x * n.x - n.y * n.y;
    return {glm::dot(u.SHAr, N) + glm::dot(u.SHBr, vB) + u.SHC.x * vC,
            glm::dot(u.SHAg, N) + glm::dot(u.SHBg, vB) + u.SHC.y * vC,
            glm::dot(u.SHAb, N) + glm::dot(u.SHBb, vB) + u.SHC.z * vC};
}

// The real SH basis with the Condon-Shortley phase (Sloan's D3DX basis, Babylon.js's
// SH3ylmBasisConstants), exact constants.
void basisCS(glm::dvec3 d, double* Y) {
    const double x = d.x, y = d.y, z = d.z;
    Y[0] = std::sqrt(1 / (4 * pi));
    Y[1] = -std::sqrt(3 / (4 * pi)) * y;
    Y[2] = std::sqrt(3 / (4 * pi)) * z;
    Y[3] = -std::sqrt(3 / (4 * pi)) * x;
    Y[4] = std::sqrt(15 / (4 * pi)) * x * y;
    Y[5] = -std::sqrt(15 / (4 * pi)) * y * z;
    Y[6] = std::sqrt(5 / (16 * pi)) * (3 * z * z - 1);
    Y[7] = -std::sqrt(15 / (4 * pi)) * x * z;
    Y[8] = std::sqrt(15 / (16 * pi)) * (x * x - y * y);
}

// Filament's shader (light_indirect.fs, Irradiance_SphericalHarmonics) at a world normal: the
// polynomial of the pre-scaled SH, clamped at 0.
glm::dvec3 filamentIrradianceSh(const ExportCoefficients& sh, glm::dvec3 n) {
    const double x = n.x, y = n.y, z = n.z;
    const glm::dvec3 e = sh[0] + sh[1] * y + sh[2] * z + sh[3] * x + sh[4] * (y * x) +
                         sh[5] * (y * z) + sh[6] * (3 * z * z - 1) + sh[7] * (z * x) +
                         sh[8] * (x * x - y * y);
    return glm::max(e, glm::dvec3(0.0));
}

// Filament's IndirectLight::Builder::radiance (IndirectLight.cpp): its A[k], Sloan's polynomial
// constants with the Condon-Shortley signs times <cos> / pi, as Filament writes them.
ExportCoefficients filamentFromRadiance(const ExportCoefficients& L) {
    const double sqrtPi = std::sqrt(pi), s3 = std::sqrt(3.0), s5 = std::sqrt(5.0), s15 = std::sqrt(15.0);
    const double C[3] = {pi, 2.0943951, 0.785398};
    const double A[9] = {1 / (2 * sqrtPi) * C[0] / pi,  -s3 / (2 * sqrtPi) * C[1] / pi,
                         s3 / (2 * sqrtPi) * C[1] / pi, -s3 / (2 * sqrtPi) * C[1] / pi,
                         s15 / (2 * sqrtPi) * C[2] / pi, -s15 / (2 * sqrtPi) * C[2] / pi,
                         s5 / (4 * sqrtPi) * C[2] / pi, -s15 / (2 * sqrtPi) * C[2] / pi,
                         s15 / (4 * sqrtPi) * C[2] / pi};
    ExportCoefficients out{};
    for (int k = 0; k < 9; ++k) out[k] = L[k] * A[k];
    return out;
}

constexpr double kA[9] = {pi, 2 * pi / 3, 2 * pi / 3, 2 * pi / 3, pi / 4, pi / 4, pi / 4, pi / 4, pi / 4};

// Our E(n) for a normal given in the threejs frame: sum_lm A_l L_lm Y_lm(n) (eq. 11).
glm::dvec3 ourIrradianceThreeJs(const RadianceSH& paper, glm::dvec3 nThree) {
    return evaluateIrradiance(toFrame(paper, Frame::ThreeJs), nThree);  // eq. 11
}

class ExportsTest : public ::testing::TestWithParam<Frame> {
protected:
    ProbeResult result = analyze(colourfulEquirect(40, 9, 200.0f), GetParam());
    RadianceSH paper = paperRadiance(result);
};

TEST_P(ExportsTest, ThreeJsGetIrradianceAtIsOurIrradiance) {
    const ThreeJsExport e = threeJsExport(paper);
    RelativeError err;
    for (glm::dvec3 n : normals26()) err.add(threeGetIrradianceAt(e.coefficients, n), ourIrradianceThreeJs(paper, n));
    EXPECT_LT(err.worst(), 1e-5);  // three.js's constants have six digits
}

TEST_P(ExportsTest, UnityShadeSH9IsIrradianceOverPiWithZFlipped) {
    const UnityExport e = unityExport(paper);
    RelativeError err;
    for (glm::dvec3 u : normals26()) {
        const glm::dvec3 nThree(u.x, u.y, -u.z);  // unity (x, y, z) = threejs (x, y, -z)
        err.add(shadeSH9(e, u), ourIrradianceThreeJs(paper, nThree) / pi);
    }
    EXPECT_LT(err.worst(), 1e-12);
}

TEST_P(ExportsTest, UnitySphericalHarmonicsL2IsCondonShortleyRadiance) {
    const UnityExport e = unityExport(paper);
    RelativeError err;
    for (glm::dvec3 u : normals26()) {
        double Y[9];
        basisCS(u, Y);
        glm::dvec3 sum(0.0);
        for (int k = 0; k < 9; ++k) sum += kA[k] / pi * e.sphericalHarmonicsL2[k] * Y[k];
        err.add(sum, shadeSH9(e, u));
    }
    EXPECT_LT(err.worst(), 1e-12);
    // Sloan's SetSHEMapConstants, numerically: SHAr.w = C0 U0 - C3 U6, SHBr.z = 3 C3 U6.
    const auto& U = e.sphericalHarmonicsL2;
    EXPECT_NEAR(e.SHAr.w, 0.2820947918 * U[0].x - 0.0788479 * U[6].x, 1e-6 * std::abs(U[0].x));
    EXPECT_NEAR(e.SHBr.z, 3 * 0.0788479 * U[6].x, 1e-6 * std::abs(U[6].x) + 1e-15);
    EXPECT_NEAR(e.SHAr.x, -0.3257350 * U[3].x, 1e-6 * std::abs(U[3].x) + 1e-15);
    EXPECT_EQ(e.SHC.w, 1.0);
}

// Babylon's glTF loader puts glTF (x, y, z) at world (-x, y, z) (its __root__ node) and
// evaluates the extension's SH at the world normal; the glTF frame is our threejs frame.
TEST_P(ExportsTest, GltfCoefficientsAreCondonShortleyIrradianceAtBabylonsWorldNormal) {
    const GltfExport e = gltfExport(paper);
    RelativeError err;
    for (glm::dvec3 n : normals26()) {  // n in the glTF frame = threejs frame
        double Y[9];
        basisCS({-n.x, n.y, n.z}, Y);
        glm::dvec3 E(0.0);
        for (int k = 0; k < 9; ++k) E += e.irradianceCoefficients[k] * Y[k];
        err.add(E, ourIrradianceThreeJs(paper, n));
    }
    EXPECT_LT(err.worst(), 1e-12);
}

// Filament's world is the threejs frame; its shader shows E(n)/pi (albedo 1, intensity and
// exposure 1), here against the document's matrices (eq. 13) and against eq. 11.
TEST_P(ExportsTest, FilamentShaderShowsIrradianceOverPiAtTheThreeJsNormal) {
    const FilamentExport e = filamentExport(paper);
    const IrradianceMatrices M = irradianceMatrices(toFrame(paper, Frame::ThreeJs));
    RelativeError matrices, series;
    for (glm::dvec3 n : normals26()) {
        matrices.add(filamentIrradianceSh(e.irradiance, n), evaluateIrradiance(M, n) / pi);
        series.add(filamentIrradianceSh(e.irradiance, n), ourIrradianceThreeJs(paper, n) / pi);
    }
    EXPECT_LT(matrices.worst(), 1e-12);
    EXPECT_LT(series.worst(), 1e-12);
    // Mirrored in x (the paper frame's coefficients) or with Condon-Shortley signs, it is wrong.
    ExportCoefficients mirrored = e.irradiance, condonShortley = e.irradiance;
    for (int k : {3, 4, 7}) mirrored[k] = -mirrored[k];
    for (int k : {1, 3, 5, 7}) condonShortley[k] = -condonShortley[k];
    RelativeError wrongMirror, wrongSigns;
    for (glm::dvec3 n : normals26()) {
        wrongMirror.add(filamentIrradianceSh(mirrored, n), evaluateIrradiance(M, n) / pi);
        wrongSigns.add(filamentIrradianceSh(condonShortley, n), evaluateIrradiance(M, n) / pi);
    }
    EXPECT_GT(wrongMirror.worst(), 0.05);
    EXPECT_GT(wrongSigns.worst(), 0.05);
}

// radiance(3, L) with our Condon-Shortley radiance gives the irradiance(3, sh) array.
TEST_P(ExportsTest, FilamentRadianceThroughFilamentsConstantsIsTheIrradianceArray) {
    const FilamentExport e = filamentExport(paper);
    const ExportCoefficients sh = filamentFromRadiance(e.radiance);
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c)  // Filament's <cos> has seven digits
            EXPECT_NEAR(sh[k][c], e.irradiance[k][c], 1e-6 * std::abs(e.irradiance[0][c])) << k;
}

TEST_P(ExportsTest, GlslMatricesAreTheRequestedFramesIrradiance) {
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        const GlslExport e = glslExport(paper, frame);
        EXPECT_EQ(e.frame, frame);
        RelativeError err;
        for (glm::dvec3 n : normals26())  // eq. 13 against eq. 11 in that frame
            err.add(evaluateIrradiance(e.matrices, n), evaluateIrradiance(toFrame(paper, frame), n));
        EXPECT_LT(err.worst(), 1e-12);
    }
}

INSTANTIATE_TEST_SUITE_P(BothResultFrames, ExportsTest, ::testing::Values(Frame::ThreeJs, Frame::Paper),
                         [](const auto& p) { return std::string(frameName(p.param)); });

TEST(Exports, DoNotDependOnTheFrameTheResultWasComputedIn) {
    const Image image = colourfulEquirect();
    const RadianceSH a = paperRadiance(analyze(image, Frame::ThreeJs));
    const RadianceSH b = paperRadiance(analyze(image, Frame::Paper));
    const UnityExport ua = unityExport(a), ub = unityExport(b);
    for (int k = 0; k < 9; ++k) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(threeJsExport(a).coefficients[k][c], threeJsExport(b).coefficients[k][c], 1e-12);
            EXPECT_NEAR(gltfExport(a).irradianceCoefficients[k][c], gltfExport(b).irradianceCoefficients[k][c], 1e-12);
            EXPECT_NEAR(ua.sphericalHarmonicsL2[k][c], ub.sphericalHarmonicsL2[k][c], 1e-12);
            EXPECT_NEAR(filamentExport(a).irradiance[k][c], filamentExport(b).irradiance[k][c], 1e-12);
        }
    }
}

// sh[k] = L_k A_l / pi |Y_k's polynomial constant|: from the textbook constants, and as the
// seven-digit numbers Filament's IndirectLight.cpp asserts.
TEST(Exports, FilamentScalesAreTheCosineLobeOverPiTimesTheBasisConstants) {
    const double sqrtPi = std::sqrt(pi);
    const double exact[9] = {1 / (2 * sqrtPi),
                             std::sqrt(3.0) / (3 * sqrtPi), std::sqrt(3.0) / (3 * sqrtPi),
                             std::sqrt(3.0) / (3 * sqrtPi),
                             std::sqrt(15.0) / (8 * sqrtPi), std::sqrt(15.0) / (8 * sqrtPi),
                             std::sqrt(5.0) / (16 * sqrtPi), std::sqrt(15.0) / (8 * sqrtPi),
                             std::sqrt(15.0) / (16 * sqrtPi)};
    const double printed[9] = {0.2820948, 0.3257350, 0.3257350, 0.3257350, 0.2731371,
                               0.2731371, 0.0788479, 0.2731371, 0.1365686};
    for (int k = 0; k < 9; ++k) {
        EXPECT_NEAR(filamentShScale(k), exact[k], 1e-15) << k;
        EXPECT_NEAR(filamentShScale(k), printed[k], 5e-8) << k;
    }
    EXPECT_EQ(filamentFromPaper({0.3, 0.5, 0.8}), glm::dvec3(-0.3, 0.5, 0.8));
}

TEST(Exports, FilamentSunTravelsAwayFromTheSunWithTheIrradianceAsColourTimesIntensity) {
    const SunLight paper{glm::normalize(glm::dvec3(0.2, 0.7, -0.4)), {6.5, 5.0, 2.0}};
    const FilamentSunExport s = filamentSunExport(paper);
    EXPECT_EQ(s.towardSun, threeJsFromPaper(paper.direction));
    EXPECT_EQ(s.direction, -s.towardSun);
    EXPECT_EQ(s.light.intensity, 6.5);
    EXPECT_LT(glm::length(s.light.colour * s.light.intensity - paper.irradiance), 1e-15);
}

TEST(Exports, DirectionMaps) {
    const glm::dvec3 d(0.3, 0.5, 0.8);
    EXPECT_EQ(threeJsFromPaper(d), glm::dvec3(-0.3, 0.5, 0.8));
    EXPECT_EQ(gltfFromPaper(d), threeJsFromPaper(d));
    EXPECT_EQ(babylonFromPaper(d), d);
    EXPECT_EQ(unityFromPaper(threeJsFromPaper(d)), glm::dvec3(0.3, 0.5, -0.8));
    EXPECT_EQ(unityFromPaper(unityFromPaper(d)), d);
}

// The consequence of the Unity frame map: a bright texel of an equirect image lights Unity
// normals most where Unity's Skybox/Panoramic shader shows that texel (ToRadialCoords:
// u = 0.5 - atan2(z, x)/(2 pi), latitude acos(y) from the top row), and three.js normals most
// where three.js shows it (u = 0.5 + atan2(z, x)/(2 pi)).
TEST(Exports, BrightTexelPeaksWhereEachToolShowsIt) {
    const int W = 64, H = 32, px = 40, py = 9;
    const RadianceSH paper = paperRadiance(analyze(colourfulEquirect(px, py, 5000.0f), Frame::ThreeJs));
    const double u = (px + 0.5) / W, theta = pi * (py + 0.5) / H;
    const double phiUnity = 2 * pi * (0.5 - u), phiThree = 2 * pi * (u - 0.5);
    const glm::dvec3 dUnity(std::cos(phiUnity) * std::sin(theta), std::cos(theta), std::sin(phiUnity) * std::sin(theta));
    const glm::dvec3 dThree(std::cos(phiThree) * std::sin(theta), std::cos(theta), std::sin(phiThree) * std::sin(theta));

    const UnityExport unity = unityExport(paper);
    const ThreeJsExport three = threeJsExport(paper);
    auto luminance = [](glm::dvec3 c) { return c.x + c.y + c.z; };
    const double peakUnity = luminance(shadeSH9(unity, dUnity));
    const double peakThree = luminance(threeGetIrradianceAt(three.coefficients, dThree));
    // Fibonacci sphere: no direction beats the texel's own, and the nearest rivals are close to it.
    const int count = 2000;
    double bestUnity = -1e300, bestThree = -1e300;
    glm::dvec3 argUnity(0.0), argThree(0.0);
    for (int i = 0; i < count; ++i) {
        const double z = 1 - (2 * i + 1.0) / count, r = std::sqrt(1 - z * z), a = i * pi * (3 - std::sqrt(5.0));
        const glm::dvec3 n(r * std::cos(a), z, r * std::sin(a));
        const double lu = luminance(shadeSH9(unity, n)), lt = luminance(threeGetIrradianceAt(three.coefficients, n));
        if (lu > bestUnity) bestUnity = lu, argUnity = n;
        if (lt > bestThree) bestThree = lt, argThree = n;
    }
    EXPECT_GE(peakUnity, bestUnity * (1 - 1e-4));
    EXPECT_GE(peakThree, bestThree * (1 - 1e-4));
    EXPECT_GT(glm::dot(argUnity, dUnity), std::cos(10 * pi / 180));
    EXPECT_GT(glm::dot(argThree, dThree), std::cos(10 * pi / 180));
    // The other candidate map, x negated (paper = Unity), would put the peak elsewhere.
    const glm::dvec3 dMirror(-dThree.x, dThree.y, dThree.z);
    EXPECT_LT(luminance(shadeSH9(unity, dMirror)), 0.8 * peakUnity);
}

TEST(Exports, OrderOnePadsTheSecondBandWithZeros) {
    const RadianceSH paper = paperRadiance(analyze(colourfulEquirect(), Frame::ThreeJs, 1));
    ASSERT_EQ(paper.order, 1);
    const ThreeJsExport three = threeJsExport(paper);
    const GltfExport gltf = gltfExport(paper);
    const UnityExport unity = unityExport(paper);
    const FilamentExport filament = filamentExport(paper);
    for (int k = 4; k < 9; ++k) {
        EXPECT_EQ(filament.irradiance[k], glm::dvec3(0.0));
        EXPECT_EQ(filament.radiance[k], glm::dvec3(0.0));
        EXPECT_EQ(three.coefficients[k], glm::dvec3(0.0));
        EXPECT_EQ(gltf.irradianceCoefficients[k], glm::dvec3(0.0));
        EXPECT_EQ(unity.sphericalHarmonicsL2[k], glm::dvec3(0.0));
    }
    EXPECT_EQ(unity.SHBr, glm::dvec4(0.0));
    EXPECT_EQ(unity.SHC, glm::dvec4(0.0, 0.0, 0.0, 1.0));
    EXPECT_NE(three.coefficients[1], glm::dvec3(0.0));
    EXPECT_EQ(glslExport(paper, Frame::ThreeJs).order, 1);
}

}  // namespace
}  // namespace probe
