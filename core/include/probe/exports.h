// Exports of the irradiance representation to other tools. Each one starts from the radiance
// coefficients in the PAPER frame and converts to the target's own frame, basis signs and
// scaling itself; the numbers here are what the tool stores, serialised by document/.
//
// Frames (all +Y up; paper = threejs with x negated, DESIGN.md):
//   threejs  three.js world space = our `threejs` frame (right-handed, camera looks down -Z).
//   gltf     glTF 2.0 (right-handed, +Y up, asset front = +Z): three.js's GLTFLoader loads it
//            untransformed, so gltf = threejs:  gltf (x, y, z) = paper (-x, y, z).
//   babylon  Babylon.js's default left-handed world, where its glTF loader evaluates the SH of
//            EXT_lights_image_based: the loader's `__root__` node (rotation [0, 1, 0, 0], scale
//            [1, 1, -1]) puts glTF (x, y, z) at (-x, y, z) and leaves the environment
//            untransformed, so  babylon (x, y, z) = gltf (-x, y, z) = paper (x, y, z).
//   unity    Unity world space (left-handed, +Y up, +Z forward, +X right). We map it so that
//            Unity's own equirect sampling (Skybox/Panoramic and the lat-long cubemap importer:
//            u = 0.5 - atan2(z, x)/(2 pi), v from the top = acos(y)/pi) sees the same texel as
//            three.js does (u = 0.5 + atan2(z, x)/(2 pi)):  unity (x, y, z) = threejs (x, y, -z)
//            = paper (-x, y, -z).  A reflection, so handedness flips as it must.
//
//   filament Filament's world (right-handed, +Y up), where its shader evaluates the SH at the
//            world normal: filament = threejs = paper (-x, y, z).
//
// Bases (index k = l*l + l + m everywhere): ours and three.js's have no Condon-Shortley phase;
// Unity's SphericalHarmonicsL2 (Sloan, "Stupid SH Tricks") and Babylon.js's SphericalHarmonics
// (the reference reader of EXT_lights_image_based) carry it: Y_lm^CS = (-1)^m Y_lm, so their
// coefficients are ours times (-1)^m (k = 1, 3, 5, 7 change sign).
#pragma once

#include <array>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>

#include "probe/coefficients.h"
#include "probe/probe.h"

namespace probe {

constexpr int kExportCoefficients = 9;  // every export holds l <= 2; order 1 pads with zeros
using ExportCoefficients = std::array<glm::dvec3, kExportCoefficients>;

// The radiance of a result in the paper frame, whatever frame the result was computed in
// (toFrame is an involution). Exports take only this, so no frame can be applied twice.
RadianceSH paperRadiance(const ProbeResult& result);

// Direction maps from the paper frame (each one its own inverse).
glm::dvec3 threeJsFromPaper(glm::dvec3 paper);  // (-x, y, z)
glm::dvec3 gltfFromPaper(glm::dvec3 paper);     // (-x, y, z)
glm::dvec3 babylonFromPaper(glm::dvec3 paper);  // (x, y, z)
glm::dvec3 unityFromPaper(glm::dvec3 paper);    // (-x, y, -z)
glm::dvec3 filamentFromPaper(glm::dvec3 paper); // (-x, y, z)

// The `sun=1` light in the paper frame: the unit direction toward it and the irradiance it
// gives a surface facing it (sun.h). Each export turns it into its tool's light.
struct SunLight {
    glm::dvec3 direction{0.0, 1.0, 0.0};
    glm::dvec3 irradiance{0.0};
};

// A light's colour and intensity with colour * intensity = `value`: intensity the largest
// channel, colour in [0, 1] (white for a zero value).
struct ColourIntensity {
    glm::dvec3 colour{1.0};
    double intensity = 0.0;
};
ColourIntensity colourIntensity(glm::dvec3 value);

// three.js DirectionalLight: position = direction (target at the origin), and colour *
// intensity = the irradiance: three's RE_Direct adds dotNL * colour * intensity *
// BRDF_Lambert (albedo / pi), so a white surface facing it shows irradiance / pi, the same
// units as the LightProbe's getIrradianceAt.
struct ThreeJsSunExport {
    glm::dvec3 position{0.0};
    ColourIntensity light;
};
ThreeJsSunExport threeJsSunExport(const SunLight& paper);

// glTF KHR_lights_punctual directional light: it shines along its node's local -Z, so the
// node's rotation takes +Z to the direction toward the sun (glTF frame); colour * intensity =
// the irradiance. The quaternion is [x, y, z, w].
struct GltfSunExport {
    glm::dvec3 direction{0.0};  // toward the light, glTF frame
    glm::dvec4 rotation{0.0, 0.0, 0.0, 1.0};
    ColourIntensity light;
};
GltfSunExport gltfSunExport(const SunLight& paper);

// Unity directional light: transform.forward = -direction (Unity frame); Unity's diffuse
// shading (like ShadeSH9) leaves out the 1/pi, so colour * intensity = irradiance / pi.
struct UnitySunExport {
    glm::dvec3 direction{0.0};  // toward the light, Unity frame
    glm::dvec3 forward{0.0};
    ColourIntensity light;
};
UnitySunExport unitySunExport(const SunLight& paper);

// three.js: THREE.SphericalHarmonics3.coefficients, radiance L_lm in three.js's basis (the
// paper's, no Condon-Shortley phase), threejs frame. sh.getIrradianceAt(n) then returns E(n)
// (no 1/pi; three's BRDF_Lambert divides by pi later).
struct ThreeJsExport {
    ExportCoefficients coefficients{};
};
ThreeJsExport threeJsExport(const RadianceSH& paper);

// glTF EXT_lights_image_based `irradianceCoefficients`: irradiance E_lm = A_l L_lm in the
// Condon-Shortley basis, in the babylon frame (= paper), so that a glTF normal n lit in Babylon
// gets E(n) = sum_k E_k Y_k^CS(babylonFromGltf n). This is how Babylon.js, the extension's
// reference reader, uses them (SphericalHarmonics.FromArray, then
// convertIrradianceToLambertianRadiance: / pi, evaluated at the world normal).
struct GltfExport {
    ExportCoefficients irradianceCoefficients{};
};
GltfExport gltfExport(const RadianceSH& paper);

// Unity: the SphericalHarmonicsL2 coefficients (raw radiance with Condon-Shortley phase, Unity
// frame, sh[channel, k]) and the seven shader constants Unity derives from them (Sloan's
// SetSHEMapConstants, Appendix A10) for ShadeSH9 in UnityCG.cginc, which evaluates, with
// n = (x, y, z) a unit world normal, N = (x, y, z, 1) and vB = (xy, yz, zz, zx):
//   ShadeSH9(N).c = dot(SHAc, N) + dot(SHBc, vB) + SHC.c (x^2 - y^2)  =  E(n)/pi
// (E in the Unity frame; linear colour space; a white Lambertian surface shows ShadeSH9).
struct UnityExport {
    ExportCoefficients sphericalHarmonicsL2{};
    glm::dvec4 SHAr{0.0}, SHAg{0.0}, SHAb{0.0};
    glm::dvec4 SHBr{0.0}, SHBg{0.0}, SHBb{0.0};
    glm::dvec4 SHC{0.0};  // w = 1, as Unity sets it
};
UnityExport unityExport(const RadianceSH& paper);

// Filament: IndirectLight::Builder::irradiance(3, sh) (JS: irradianceSh(3, floats)) takes the
// SH pre-scaled for its shader, which shows, at a world normal n = (x, y, z),
//   max(sh0 + sh1 y + sh2 z + sh3 x + sh4 yx + sh5 yz + sh6 (3z^2 - 1) + sh7 zx + sh8 (x^2 - y^2), 0)
// times albedo * intensity * exposure: so sh_k = L_k (A_l / pi) c_k, with c_k the constant of
// Y_k's polynomial (K_00, K_11, 2 (3 K_22), K_20 / 2, 3 K_22 in our basis), makes it E(n)/pi.
// Filament's radiance(3, L) takes Condon-Shortley radiance instead and applies the same
// constants with the phase's signs (IndirectLight.cpp), so `radiance` is L_k (-1)^m.
struct FilamentExport {
    ExportCoefficients irradiance{};  // sh[k] for irradiance(3, sh), filament frame
    ExportCoefficients radiance{};    // L for radiance(3, L): Condon-Shortley radiance, same frame
};
FilamentExport filamentExport(const RadianceSH& paper);
// (A_l / pi) c_k: the factor from our threejs-frame L_k to Filament's sh[k].
double filamentShScale(int k);

// Filament LightManager::Type::SUN: `direction` is the way its light travels (minus the
// direction toward the sun, filament frame); its diffuse term is colour * intensity * exposure *
// albedo / pi * max(n . toward, 0), so colour * intensity = the irradiance, in the probe's units
// (Filament calls them lux).
struct FilamentSunExport {
    glm::dvec3 towardSun{0.0};
    glm::dvec3 direction{0.0};
    ColourIntensity light;
};
FilamentSunExport filamentSunExport(const SunLight& paper);

// GLSL: the matrices of eq. 12 in `frame` (the frame the probe document was asked in), which a
// shader evaluates as E(n) = n^T M n, n = (x, y, z, 1). No 1/pi: it returns E(n).
struct GlslExport {
    Frame frame = Frame::ThreeJs;
    int order = 2;
    IrradianceMatrices matrices;
    std::optional<SunLight> sun;  // in `frame`: sunDirection and sunIrradiance constants
};
GlslExport glslExport(const RadianceSH& paper, Frame frame);
GlslExport glslExport(const RadianceSH& paper, Frame frame, const SunLight& sunPaper);

}  // namespace probe
