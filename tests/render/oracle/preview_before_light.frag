#version 300 es
// The preview of DESIGN.md: a white Lambertian unit sphere lit by the irradiance matrices,
// seen by the orthographic camera of common.glsl. A sphere pixel shows 2^EV E(n)/pi, tone
// mapped and sRGB encoded for an RGBA8 target, or left linear for a float target.

uniform mat4 uMr;  // E(n) = n^T M n per channel, column-major (uniformMatrix4fv, no transpose)
uniform mat4 uMg;
uniform mat4 uMb;
uniform float uExposureEv;  // pixel = 2^EV * value
uniform int uTonemap;       // 0: none (clamp), 1: aces
uniform int uBackground;    // 0: transparent outside the sphere, 1: the environment
uniform sampler2D uEnvironment;  // equirect radiance in the requested frame, top row first
uniform int uLinearOutput;  // 1: write 2^EV * value unclamped, no tone map, no sRGB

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

void main() {
    vec2 p = vPosition;
    if (dot(p, p) <= 1.0) {
        vec3 n = sphereNormal(p);
        // A white Lambertian surface reflects radiance E(n)/pi.
        fragColor = shade(irradianceRH(uMr, uMg, uMb, n) / PI);
    } else if (uBackground == 1) {
        fragColor = shade(texture(uEnvironment, equirectUv(backgroundDirection(p))).rgb);
    } else {
        fragColor = vec4(0.0);
    }
}
