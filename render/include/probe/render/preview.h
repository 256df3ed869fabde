// What a preview render is asked for and what it gives back (DESIGN.md, "Preview"): an
// orthographic view of a white Lambertian unit sphere filling a square image, camera on +Z
// looking toward -Z with +Y up, lit by the irradiance matrices of the requested frame.
// Each sphere pixel shows 2^EV E(n)/pi; outside the sphere: transparent, or the environment.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "probe/coefficients.h"
#include "probe/image.h"

namespace probe::render {

enum class Tonemap { None, Aces };  // none: clamp to [0, 1]; aces: three.js ACESFilmic (Hill fit)

std::string_view tonemapName(Tonemap tonemap);              // "none", "aces"
std::optional<Tonemap> parseTonemap(std::string_view name);  // nullopt for unknown names

enum class Output {
    Png,          // RGBA8 sRGB (tone mapped) encoded as PNG bytes
    LinearFloat,  // RGBA32F linear 2^EV * value, no tone map, no sRGB (exact readback tests)
};

// A Blinn-Phong point light in the preview's world: the unit sphere
// at the origin, the camera on +Z looking toward -Z, +Y up, axes of the requested frame.
struct PointLight {
    glm::dvec3 position{0.0, 0.0, 3.0};  // `light=x,y,z`: outside the sphere (|position| > 1)
    glm::dvec3 intensity{1.0};  // `intensity`: the irradiance facing the light at distance 1,
                                // falling off as 1/d^2
    glm::dvec3 specular{0.5};   // `specular`: Blinn-Phong specular colour
    double hardness = 32.0;     // `hardness`: Blinn exponent, 1..10000
};

// Off by default (on() false): a sphere pixel shows 2^EV E(n)/pi, bit for bit the plain
// preview without lights. On: 2^EV (envStrength E(n)/pi + ambient + point light) with the
// point light of shaders/common.glsl's blinnPhong (Lambertian albedo 1 plus normalised
// Blinn-Phong); the background (background=1) is not changed. Every value is finite and within
// the bounds below.
struct PreviewLighting {
    double envStrength = 1.0;     // `env_strength`: multiplies E(n)/pi, 0..1e9
    glm::dvec3 ambient{0.0};      // `ambient`: radiance added to every sphere pixel (what a
                                  // uniform sky of that radiance adds), 0..1e9 per channel
    bool pointLight = false;      // `light=x,y,z` turns it on, `light=off` (the default) off
    PointLight light;             // read only when pointLight

    bool on() const { return pointLight || envStrength != 1.0 || ambient != glm::dvec3(0.0); }
};

constexpr double kMaxLightValue = 1e9;     // intensity, specular, ambient, env_strength
constexpr double kMaxLightDistance = 1e3;  // each coordinate of the light's position
constexpr double kMinHardness = 1.0, kMaxHardness = 1e4;

// "" when every value of `lighting` is finite and within its bounds, otherwise why not.
std::string validateLighting(const PreviewLighting& lighting);

constexpr int kMinPreviewSize = 1;
constexpr int kMaxPreviewSize = 2048;  // `size` past 2048 is refused (400)

struct PreviewRequest {
    IrradianceMatrices matrices;  // in the requested frame (ProbeResult::matrices)
    int size = 256;               // the image is size x size pixels
    double exposureEv = 0.0;      // pixel = 2^EV * value
    Tonemap tonemap = Tonemap::None;
    bool background = false;      // show the environment outside the sphere
    // Required when background is set: the probe as a small equirect image in the same frame,
    // from probe::resampleToEquirect (resample.h).
    std::shared_ptr<const Image> backgroundEquirect;
    // Names the background image for the per-context texture cache (e.g. "<probe id>/<frame>");
    // empty: uploaded for this render only. One key must always name the same pixels.
    std::string backgroundKey;
    Output output = Output::Png;
    PreviewLighting lighting{};   // off by default
    // sun=1: `matrices` are the residual's and this light is added: E(n) += irradiance
    // max(n.d, 0) (direction unit, toward the light, requested frame).
    struct SunLight {
        glm::dvec3 direction{0.0, 1.0, 0.0};
        glm::dvec3 irradiance{0.0};
    };
    std::optional<SunLight> sun;
};

enum class RenderStatus {
    Ok,
    BadRequest,   // the request is invalid (size out of range, missing background image, ...)
    Unavailable,  // no EGL display or context could be had (see Renderer::unavailableReason)
    Overloaded,   // the queue is full; try again later
    Failed,       // a GL error or an encoding failure
};

std::string_view renderStatusName(RenderStatus status);  // "ok", "bad_request", ...

struct RenderTimings {
    double queueMs = 0.0;   // waiting for a render thread
    double drawMs = 0.0;    // uniforms, texture upload, draw and readback
    double encodeMs = 0.0;  // PNG encoding
};

struct RenderResult {
    RenderStatus status = RenderStatus::Failed;
    std::string error;               // empty when status is Ok
    int width = 0, height = 0;
    std::vector<std::uint8_t> png;   // Output::Png
    std::vector<float> rgba;         // Output::LinearFloat: 4 floats per pixel, top row first
    RenderTimings timings;
    int context = -1;                // which render thread's context drew it (0..threads-1)

    bool ok() const { return status == RenderStatus::Ok; }
    static RenderResult failure(RenderStatus status, std::string error);
};

// An empty string when the request can be rendered, otherwise why not.
std::string validatePreviewRequest(const PreviewRequest& request);

}  // namespace probe::render
