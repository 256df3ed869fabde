#version 300 es
// The web page's second view: a small ray-cast scene (two spheres and a box on a round floor)
// of Lambertian surfaces lit by the irradiance matrices, the environment behind it, seen by an
// orbiting perspective camera. Drawn with fullscreen.vert; common.glsl is inserted after the
// first line as for the preview. Everything (scene, camera, matrices, environment) is in the
// frame threejs: the page converts a document of another frame (web/frames.js), so the picture
// does not depend on the frame its numbers are given in. A surface of albedo a shows a E(n)/pi, times an optional ambient
// occlusion term (the analytic occlusion of a sphere; the box counts as its inscribed sphere),
// an approximation the matrices alone do not give: the matrices light an unoccluded surface.
// With uLighting = 1 the preview's lights (preview.frag) light it too: uEnvStrength
// scales a E(n)/pi, uAmbient adds a uAmbient (a uniform sky, occluded like the probe's light),
// and the point light at uLightPosition (the same coordinates, in this scene's world: floor at
// y = 0, objects around the origin) adds a blinnPhong term, diffuse times the albedo, with a
// hard shadow. Off (0, what GL starts every uniform at) the scene has the probe's light only.
// With uSun = 1 (sun=1, the page's "sun from the probe") the matrices are the residual's and
// the extracted sun is a directional light: a albedo uSunIrradiance max(n.d, 0)/pi, zero in
// another object's shadow (the same traced shadow ray as the point light's), scaled by
// uEnvStrength as in preview.frag; the ambient occlusion applies to the residual only.

uniform mat4 uMr;  // E(n) = n^T M n per channel, column-major
uniform mat4 uMg;
uniform mat4 uMb;
uniform float uExposureEv;  // pixel = 2^EV * value
uniform int uTonemap;       // 0: none (clamp), 1: aces
uniform int uEnvironmentSource;  // 0: uEnvironment (equirect), 1: the SH radiance uSh
uniform sampler2D uEnvironment;  // equirect radiance in the three.js convention, top row first
uniform vec3 uSh[9];        // radiance coefficients L_lm, index l*l + l + m, frame threejs
uniform int uShCount;       // 4 (order 1) or 9 (order 2)
uniform int uOcclusion;     // 1: ambient occlusion between the objects and the floor
uniform vec3 uCameraPosition;
uniform vec3 uCameraRight;  // unit, the image's +x
uniform vec3 uCameraUp;     // unit, the image's +y
uniform vec3 uCameraForward;  // unit, toward the scene
uniform vec2 uTanHalfFov;   // tan(fov/2) horizontally and vertically
uniform vec2 uPixelSize;    // one pixel in vPosition units (2/width, 2/height)
uniform int uLighting;         // as preview.frag: 1 for the lights below
uniform float uEnvStrength;    // multiplies E(n)/pi (not the background)
uniform vec3 uAmbient;         // radiance of a uniform sky added to the probe's light
uniform int uPointLight;       // 1: the point light is on
uniform vec3 uLightPosition;   // in the scene's world
uniform vec3 uLightIntensity;  // irradiance facing the light at distance 1 (1/d^2 falloff)
uniform vec3 uSpecular;        // Blinn-Phong specular colour
uniform float uHardness;       // Blinn exponent, >= 1
uniform int uSun;              // 1: the matrices are the residual's, the sun is a light
uniform vec3 uSunDirection;    // unit, toward the sun, frame threejs
uniform vec3 uSunIrradiance;   // on a surface facing the sun

in vec2 vPosition;
out vec4 fragColor;

const float kFloorRadius = 3.2;
const vec4 kSphereA = vec4(-0.85, 0.62, 0.15, 0.62);  // centre, radius
const vec4 kSphereB = vec4(0.78, 0.34, 0.72, 0.34);
const vec3 kBoxCentre = vec3(0.55, 0.42, -0.75);
const vec3 kBoxHalf = vec3(0.42);
const float kBoxAngle = 0.5;  // radians about +Y
const vec3 kAlbedoFloor = vec3(0.55);
const vec3 kAlbedoA = vec3(0.8);
const vec3 kAlbedoB = vec3(0.8, 0.25, 0.2);
const vec3 kAlbedoBox = vec3(0.25, 0.45, 0.8);

struct Hit {
    float t;
    vec3 normal;
    vec3 albedo;
    int object;  // 0: none, 1: floor, 2: sphere A, 3: sphere B, 4: box
};

void hitSphere(vec3 ro, vec3 rd, vec4 s, vec3 albedo, int object, inout Hit hit) {
    vec3 oc = ro - s.xyz;
    float b = dot(oc, rd);
    float c = dot(oc, oc) - s.w * s.w;
    float h = b * b - c;
    if (h < 0.0) return;
    float t = -b - sqrt(h);
    if (t > 1e-4 && t < hit.t) hit = Hit(t, (ro + t * rd - s.xyz) / s.w, albedo, object);
}

mat3 boxRotation() {  // local -> world, about +Y
    float c = cos(kBoxAngle), s = sin(kBoxAngle);
    return mat3(vec3(c, 0.0, -s), vec3(0.0, 1.0, 0.0), vec3(s, 0.0, c));
}

void hitBox(vec3 ro, vec3 rd, inout Hit hit) {
    mat3 r = boxRotation();
    mat3 ri = transpose(r);
    vec3 o = ri * (ro - kBoxCentre);
    vec3 d = ri * rd;
    vec3 inv = 1.0 / d;
    vec3 t0 = (-kBoxHalf - o) * inv;
    vec3 t1 = (kBoxHalf - o) * inv;
    vec3 tmin = min(t0, t1), tmax = max(t0, t1);
    float tn = max(max(tmin.x, tmin.y), tmin.z);
    float tf = min(min(tmax.x, tmax.y), tmax.z);
    if (tn > tf || tn < 1e-4 || tn >= hit.t) return;
    vec3 n = tn == tmin.x ? vec3(-sign(d.x), 0.0, 0.0)
           : tn == tmin.y ? vec3(0.0, -sign(d.y), 0.0) : vec3(0.0, 0.0, -sign(d.z));
    hit = Hit(tn, r * n, kAlbedoBox, 4);
}

void hitFloor(vec3 ro, vec3 rd, inout Hit hit) {
    if (rd.y >= 0.0 || ro.y <= 0.0) return;
    float t = -ro.y / rd.y;
    vec3 p = ro + t * rd;
    if (t < hit.t && dot(p.xz, p.xz) <= kFloorRadius * kFloorRadius)
        hit = Hit(t, vec3(0.0, 1.0, 0.0), kAlbedoFloor, 1);
}

Hit trace(vec3 ro, vec3 rd) {
    Hit hit = Hit(1e30, vec3(0.0), vec3(0.0), 0);
    hitFloor(ro, rd, hit);
    hitSphere(ro, rd, kSphereA, kAlbedoA, 2, hit);
    hitSphere(ro, rd, kSphereB, kAlbedoB, 3, hit);
    hitBox(ro, rd, hit);
    return hit;
}

// Fraction of the cosine-weighted hemisphere above (p, n) that a sphere hides (exact for a
// sphere wholly above the horizon).
float sphereOcclusion(vec3 p, vec3 n, vec4 s) {
    vec3 v = s.xyz - p;
    float d2 = dot(v, v);
    return max(dot(n, v), 0.0) * inversesqrt(d2) * s.w * s.w / d2;
}

float occlusion(vec3 p, vec3 n, int object) {
    float occ = 0.0;
    if (object != 2) occ += sphereOcclusion(p, n, kSphereA);
    if (object != 3) occ += sphereOcclusion(p, n, kSphereB);
    if (object != 4) occ += sphereOcclusion(p, n, vec4(kBoxCentre, kBoxHalf.x * 1.1));
    if (object != 1 && n.y < 0.0) occ += -n.y * 0.5 * smoothstep(2.0, 0.0, p.y);  // the floor below
    return clamp(1.0 - occ, 0.0, 1.0);
}

// Radiance from the SH coefficients (the probe's low-frequency part) in direction d.
vec3 shRadiance(vec3 d) {
    vec3 r = 0.282095 * uSh[0] + 0.488603 * (d.y * uSh[1] + d.z * uSh[2] + d.x * uSh[3]);
    if (uShCount > 4) {
        r += 1.092548 * (d.x * d.y * uSh[4] + d.y * d.z * uSh[5] + d.x * d.z * uSh[7]);
        r += 0.315392 * (3.0 * d.z * d.z - 1.0) * uSh[6] + 0.546274 * (d.x * d.x - d.y * d.y) * uSh[8];
    }
    return max(r, vec3(0.0));
}

vec3 environment(vec3 d) {
    if (uEnvironmentSource == 1) return shRadiance(d);
    return texture(uEnvironment, equirectUv(d)).rgb;
}

// The point light's contribution at p (normal n, toward the eye v): blinnPhong's Lambertian
// part times the albedo plus its specular lobe, zero in the shadow of another object.
vec3 pointLight(vec3 p, vec3 n, vec3 v, vec3 albedo) {
    vec3 toLight = uLightPosition - p;
    float distance = length(toLight);
    if (dot(n, toLight) <= 0.0) return vec3(0.0);
    Hit blocker = trace(p + 1e-3 * n, toLight / distance);
    if (blocker.object != 0 && blocker.t < distance) return vec3(0.0);
    vec3 diffuse = blinnPhong(n, p, v, uLightPosition, uLightIntensity, vec3(0.0), uHardness);
    vec3 full = blinnPhong(n, p, v, uLightPosition, uLightIntensity, uSpecular, uHardness);
    return albedo * diffuse + (full - diffuse);
}

// The sun's irradiance at p (normal n): uSunIrradiance max(n.d, 0), zero where another object
// hides the sun (a shadow ray toward it, as the point light's).
vec3 sunIrradiance(vec3 p, vec3 n) {
    float cosine = dot(n, uSunDirection);
    if (cosine <= 0.0) return vec3(0.0);
    if (trace(p + 1e-3 * n, uSunDirection).object != 0) return vec3(0.0);
    return uSunIrradiance * cosine;
}

vec3 radiance(vec2 p) {
    vec3 rd = normalize(uCameraForward + p.x * uTanHalfFov.x * uCameraRight +
                        p.y * uTanHalfFov.y * uCameraUp);
    Hit hit = trace(uCameraPosition, rd);
    if (hit.object == 0) return environment(rd);
    vec3 pos = uCameraPosition + hit.t * rd;
    vec3 e = max(irradianceRH(uMr, uMg, uMb, hit.normal), vec3(0.0));
    float ao = uOcclusion == 1 ? occlusion(pos, hit.normal, hit.object) : 1.0;
    vec3 sun = uSun == 1 ? hit.albedo * sunIrradiance(pos, hit.normal) / PI : vec3(0.0);
    vec3 l;
    if (uLighting == 1) {
        l = hit.albedo * (uEnvStrength * e / PI + uAmbient) * ao + uEnvStrength * sun;
        if (uPointLight == 1) l += pointLight(pos, hit.normal, -rd, hit.albedo);
    } else {
        l = hit.albedo * e * ao / PI + sun;
    }
    if (hit.object == 1) {  // fade the floor's rim into the environment
        float r = length(pos.xz) / kFloorRadius;
        l = mix(l, environment(rd), smoothstep(0.85, 1.0, r));
    }
    return l;
}

vec3 display(vec3 linear) {
    linear = max(exp2(uExposureEv) * linear, vec3(0.0));
    return srgbEncode(uTonemap == 1 ? tonemapAces(linear) : tonemapNone(linear));
}

void main() {
    // 2 x 2 samples per pixel, each tone mapped, then averaged (antialiased edges).
    vec3 sum = vec3(0.0);
    for (int i = 0; i < 4; ++i) {
        vec2 offset = (vec2(float(i & 1), float(i >> 1)) - 0.5) * 0.5 * uPixelSize;
        sum += display(radiance(vPosition + offset));
    }
    fragColor = vec4(sum * 0.25, 1.0);
}
