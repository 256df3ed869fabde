#version 300 es
// The preview of DESIGN.md: a white Lambertian unit sphere lit by the irradiance matrices,
// seen by the orthographic camera of common.glsl. A sphere pixel shows 2^EV E(n)/pi, tone
// mapped and sRGB encoded for an RGBA8 target, or left linear for a float target. With
// uLighting = 1 (off by default, and every uniform left at 0 keeps it off) it shows
// 2^EV (uEnvStrength E(n)/pi + uAmbient + a Blinn-Phong point light) instead.

uniform mat4 uMr;  // E(n) = n^T M n per channel, column-major (uniformMatrix4fv, no transpose)
uniform mat4 uMg;
uniform mat4 uMb;
uniform float uExposureEv;  // pixel = 2^EV * value
uniform int uTonemap;       // 0: none (clamp), 1: aces
uniform int uBackground;    // 0: transparent outside the sphere, 1: the environment
uniform sampler2D uEnvironment;  // equirect radiance in the requested frame, top row first
uniform int uLinearOutput;  // 1: write 2^EV * value unclamped, no tone map, no sRGB

// The lights (uLighting = 0: none of these is read, the image is the plain one).
uniform int uLighting;         // 1: envStrength, ambient and the point light below
uniform float uEnvStrength;    // multiplies E(n)/pi (not the background)
uniform vec3 uAmbient;         // radiance added to every sphere pixel
uniform int uPointLight;       // 1: the point light of blinnPhong (common.glsl) is on
uniform vec3 uLightPosition;   // preview world: unit sphere at the origin, camera on +Z
uniform vec3 uLightIntensity;  // irradiance facing the light at distance 1 (1/d^2 falloff)
uniform vec3 uSpecular;        // Blinn-Phong specular colour
uniform float uHardness;       // Blinn exponent, >= 1

// sun=1: the matrices are the residual's and the extracted sun is a directional light; a
// white Lambertian point shows (residual E(n) + uSunIrradiance max(n.d, 0)) / pi. Off (0) by
// default, so a renderer that never sets these draws as before.
uniform int uSun;
uniform vec3 uSunDirection;   // unit, toward the sun, requested frame
uniform vec3 uSunIrradiance;  // on a surface facing it

in vec2 vPosition;
out vec4 fragColor;

vec3 encodeDisplay(vec3 linear) {
    linear = max(linear, vec3(0.0));  // SH ringing can make E(n) negative
    vec3 mapped = uTonemap == 1 ? tonemapAces(linear) : tonemapNone(linear);
    return srgbEncode(mapped);
}

vec4 shade(vec3 radiance) {
    vec3 linear = exp2(uExposureEv) * radiance;
    return vec4(uLinearOutput == 1 ? linear : encodeDisplay(linear), 1.0);
}

// Radiance of the sphere point with normal n (the point itself is n: a unit sphere at the
// origin), seen by the orthographic camera along +Z.
vec3 sphereRadiance(vec3 n) {
    // A white Lambertian surface reflects radiance E(n)/pi.
    vec3 reflected = irradianceRH(uMr, uMg, uMb, n) / PI;
    if (uSun == 1) reflected += uSunIrradiance * max(dot(n, uSunDirection), 0.0) / PI;
    if (uLighting != 1) return reflected;
    vec3 radiance = uEnvStrength * reflected + uAmbient;
    if (uPointLight == 1) {
        radiance += blinnPhong(n, n, vec3(0.0, 0.0, 1.0), uLightPosition, uLightIntensity,
                               uSpecular, uHardness);
    }
    return radiance;
}

void main() {
    vec2 p = vPosition;
    if (dot(p, p) <= 1.0) {
        fragColor = shade(sphereRadiance(sphereNormal(p)));
    } else if (uBackground == 1) {
        fragColor = shade(texture(uEnvironment, equirectUv(backgroundDirection(p))).rgb);
    } else {
        fragColor = vec4(0.0);
    }
}
