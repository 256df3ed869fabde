#include "probe/render/preview.h"

#include <cmath>

#include <glm/geometric.hpp>

#include "range_check.h"

namespace probe::render {
namespace {

bool finite(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
            if (!std::isfinite(m[c][r])) return false;
        }
    }
    return true;
}

using detail::within;

}  // namespace

std::string validateLighting(const PreviewLighting& lighting) {
    if (!within(lighting.envStrength, 0.0, kMaxLightValue)) return "env_strength must be finite in 0..1e9";
    if (!within(lighting.ambient, 0.0, kMaxLightValue)) return "ambient must be finite in 0..1e9 per channel";
    if (!lighting.pointLight) return "";
    const PointLight& light = lighting.light;
    if (!within(light.position, -kMaxLightDistance, kMaxLightDistance) ||
        glm::dot(light.position, light.position) <= 1.0) {
        return "the light's position must be outside the unit sphere, each coordinate in -1000..1000";
    }
    if (!within(light.intensity, 0.0, kMaxLightValue)) return "intensity must be finite in 0..1e9 per channel";
    if (!within(light.specular, 0.0, kMaxLightValue)) return "specular must be finite in 0..1e9 per channel";
    if (!within(light.hardness, kMinHardness, kMaxHardness)) return "hardness must be finite in 1..10000";
    return "";
}

std::string_view tonemapName(Tonemap tonemap) { return tonemap == Tonemap::Aces ? "aces" : "none"; }

std::optional<Tonemap> parseTonemap(std::string_view name) {
    if (name == "none") return Tonemap::None;
    if (name == "aces") return Tonemap::Aces;
    return std::nullopt;
}

std::string_view renderStatusName(RenderStatus status) {
    switch (status) {
        case RenderStatus::Ok: return "ok";
        case RenderStatus::BadRequest: return "bad_request";
        case RenderStatus::Unavailable: return "renderer_unavailable";
        case RenderStatus::Overloaded: return "overloaded";
        case RenderStatus::Failed: return "render_failed";
    }
    return "render_failed";
}

RenderResult RenderResult::failure(RenderStatus status, std::string error) {
    RenderResult result;
    result.status = status;
    result.error = std::move(error);
    return result;
}

std::string validatePreviewRequest(const PreviewRequest& request) {
    if (request.size < kMinPreviewSize || request.size > kMaxPreviewSize) {
        return "size must be in " + std::to_string(kMinPreviewSize) + ".." +
               std::to_string(kMaxPreviewSize) + ", got " + std::to_string(request.size);
    }
    if (!std::isfinite(request.exposureEv) || std::abs(request.exposureEv) > 64.0) {
        return "exposure must be a finite EV in -64..64";
    }
    if (!finite(request.matrices.r) || !finite(request.matrices.g) || !finite(request.matrices.b)) {
        return "irradiance matrices must be finite";
    }
    if (std::string error = validateLighting(request.lighting); !error.empty()) return error;
    if (request.background) {
        const Image* image = request.backgroundEquirect.get();
        if (image == nullptr) return "background requested without a background image";
        if (image->width < 1 || image->height < 1 ||
            image->rgb.size() != image->texelCount() * 3) {
            return "background image is empty or its pixel count does not match its size";
        }
        if (image->width > 8192 || image->height > 8192) return "background image larger than 8192";
    }
    return "";
}

}  // namespace probe::render
