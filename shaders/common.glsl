// Functions shared by the preview shaders. This file has no #version line: the C++ renderer
// and the web page insert it right after the first line (`#version 300 es`) of a stage file,
// see README.md. Everything is in the requested direction frame (paper or threejs): the
// matrices, the sphere normal and the background's equirect texture all use that frame.

precision highp float;

const float PI = 3.14159265358979323846;

// E(n) = n^T M n with n = (x, y, z, 1), one matrix per channel (Ramamoorthi and Hanrahan
// 2001, eq. 13). probe::evaluateIrradiance(IrradianceMatrices, n) is the CPU copy.
vec3 irradianceRH(mat4 Mr, mat4 Mg, mat4 Mb, vec3 normal) {
    vec4 n = vec4(normal, 1.0);
    return vec3(dot(n, Mr * n), dot(n, Mg * n), dot(n, Mb * n));
}

// The point light of the preview and the scene: the radiance a white surface point p with unit
// normal n reflects toward the unit direction viewDir (from p to the eye), lit by a point
// light at lightPos. `intensity` is the irradiance the light gives a surface facing it at
// distance 1: it falls off as 1/d^2, E_light = intensity max(n.l, 0)/d^2. Reflected:
//   E_light (1/pi + specular (hardness + 8)/(8 pi) (n.h)^hardness),  h = normalize(l + viewDir),
// a Lambertian term of albedo 1 (E/pi, as for the probe's E(n)) plus Blinn's half-vector lobe
// (Blinn 1977) with the energy normalisation (hardness + 8)/(8 pi) of Real-Time Rendering (3rd
// ed., eq. 7.49). Zero where the light is below the surface's horizon. hardness >= 1.
vec3 blinnPhong(vec3 n, vec3 p, vec3 viewDir, vec3 lightPos, vec3 intensity, vec3 specular,
                float hardness) {
    vec3 toLight = lightPos - p;
    float distance2 = dot(toLight, toLight);
    vec3 l = toLight * inversesqrt(distance2);
    float cosTheta = dot(n, l);
    if (cosTheta <= 0.0) return vec3(0.0);
    vec3 h = normalize(l + viewDir);
    float cosThetaH = max(dot(n, h), 0.0);
    vec3 irradiance = intensity * (cosTheta / distance2);
    float lobe = (hardness + 8.0) / (8.0 * PI) * pow(cosThetaH, hardness);
    return irradiance * (1.0 / PI + specular * lobe);
}

// Tone map `aces`: three.js's ACESFilmicToneMapping, i.e. Stephen Hill's fit of the ACES
// RRT + sRGB ODT (BakingLab ACES.hlsl, matrices transposed for GLSL) with three.js's 1/0.6
// pre-scale, so a three.js scene with toneMappingExposure = 2^EV looks the same.
vec3 rrtAndOdtFit(vec3 v) {
    vec3 a = v * (v + 0.0245786) - 0.000090537;
    vec3 b = v * (0.983729 * v + 0.4329510) + 0.238081;
    return a / b;
}

vec3 tonemapAces(vec3 color) {
    const mat3 acesInput = mat3(vec3(0.59719, 0.07600, 0.02840),
                                vec3(0.35458, 0.90834, 0.13383),
                                vec3(0.04823, 0.01566, 0.83777));
    const mat3 acesOutput = mat3(vec3(1.60475, -0.10208, -0.00327),
                                 vec3(-0.53108, 1.10813, -0.07276),
                                 vec3(-0.07367, -0.00605, 1.07602));
    color = acesOutput * rrtAndOdtFit(acesInput * (color / 0.6));
    return clamp(color, 0.0, 1.0);
}

// Tone map `none`: clamp to [0, 1].
vec3 tonemapNone(vec3 color) {
    return clamp(color, 0.0, 1.0);
}

// The sRGB transfer function (IEC 61966-2-1) for a value in [0, 1].
vec3 srgbEncode(vec3 c) {
    vec3 low = 12.92 * c;
    vec3 high = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
    return mix(high, low, vec3(lessThanEqual(c, vec3(0.0031308))));
}

// Texture coordinate of direction d (unit) in an equirect image uploaded top row first
// (t = 0 is the image's top row, +Y): the three.js convention u = atan2(z, x)/(2 pi) + 0.5,
// with t = acos(y)/pi (= 0.5 - asin(y)/pi).
vec2 equirectUv(vec3 d) {
    float u = atan(d.z, d.x) / (2.0 * PI) + 0.5;
    float t = acos(clamp(d.y, -1.0, 1.0)) / PI;
    return vec2(u, t);
}

// The preview camera: orthographic on +Z looking toward -Z, +Y up; p in [-1, 1]^2 is the
// image position (x right, y up) and the unit sphere fills the square image.
// Sphere normal at p, valid where dot(p, p) <= 1.
vec3 sphereNormal(vec2 p) {
    return vec3(p, sqrt(max(1.0 - dot(p, p), 0.0)));
}

// Direction a background pixel shows: the view ray of a perspective camera at the same place
// with a 90 degree field of view, normalize(x, y, -1); the centre shows -Z (what lies behind
// the sphere) and the corners the directions 54.7 degrees off -Z.
vec3 backgroundDirection(vec2 p) {
    return normalize(vec3(p, -1.0));
}
