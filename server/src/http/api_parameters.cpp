#include "http/api_parameters.h"

namespace probe::server {
namespace {

using nlohmann::json;

json oneOf(std::initializer_list<const char*> values, const char* fallback) {
    json e = json::array();
    for (const char* v : values) e.push_back(v);
    return {{"type", "string"}, {"enum", e}, {"default", fallback}};
}

ParameterSpec query(std::string name, json schema, std::string description) {
    return {std::move(name), "query", std::move(schema), std::move(description), false};
}

// A number, or (colours) one grey value or r,g,b.
json decimal() { return {{"type", "string"}, {"pattern", R"(^[+-]?[0-9.eE+-]+$)"}}; }
json colour() {
    return {{"type", "string"},
            {"pattern", R"(^[+]?[0-9.eE+-]+(,[+]?[0-9.eE+-]+,[+]?[0-9.eE+-]+)?$)"}};
}

}  // namespace

const std::vector<ParameterSpec>& probeParameters() {
    static const std::vector<ParameterSpec> all = {
        query(
            "layout",
            oneOf({"auto", "equirect", "angular", "mirrorball", "cross", "strip", "faces"}, "auto"),
            "how the image maps to directions; auto picks by aspect ratio (faces: six multipart "
            "fields)"),
        query("order", oneOf({"1", "2"}, "2"),
              "spherical-harmonic order (4 or 9 coefficients per channel)"),
        query("frame", oneOf({"threejs", "paper"}, "threejs"),
              "the frame of the coefficients: three.js's, or the paper's (x negated)"),
        query("nonfinite", oneOf({"reject", "zero"}, "reject"),
              "NaN and infinite pixels: refused (422) or zeroed"),
        query("negative", oneOf({"keep", "clamp"}, "keep"),
              "negative pixels: kept (and counted) or clamped to 0"),
        query("encoding", oneOf({"auto", "float-be", "float-le"}, "auto"),
              "Debevec's raw .float byte order; auto sniffs an image format"),
        query("auto_exposure", oneOf({"mean", "p95", "max"}, "mean"),
              "the statistic of E(n)/pi that the auto exposure maps to exposure_target"),
        query("exposure_target",
              {{"type", "string"}, {"pattern", R"(^[+]?[0-9.eE+-]+$)"}, {"default", "0.18"}},
              "the value (> 0) that the auto exposure's statistic maps to"),
        query("normalize", oneOf({"0", "1"}, "0"),
              "1: coefficients scaled by 2^ev of the auto exposure"),
        query("window", oneOf({"none", "hann", "lanczos", "dering"}, "none"),
              "per-band scaling against ringing"),
        query("tolerance",
              {{"type", "string"}, {"pattern", R"(^[+]?[0-9.eE+-]+$)"}, {"default", "0"}},
              "project the coarsest level whose estimated relative coefficient error is <= this; "
              "0: full resolution"),
        query("format", oneOf({"json", "threejs", "unity", "gltf", "glsl"}, "json"),
              "json: the probe document; otherwise an export"),
    };
    return all;
}

const std::vector<ParameterSpec>& previewParameters() {
    static const std::vector<ParameterSpec> all = {
        query("size", {{"type", "string"}, {"pattern", "^[+]?[0-9]+$"}, {"default", "256"}},
              "width and height in pixels, 1..2048"),
        query("exposure",
              {{"type", "string"}, {"pattern", R"(^(auto|[+-]?[0-9.eE+-]+)$)"}, {"default", "auto"}},
              "EV in -64..64, or auto (the probe's auto exposure)"),
        query("tonemap", oneOf({"none", "aces"}, "none"), "tone curve before sRGB"),
        query("background", oneOf({"0", "1"}, "0"), "1: the environment behind the sphere"),
        query("light",
              {{"type", "string"},
               {"pattern", R"(^(off|[+-]?[0-9.eE+-]+,[+-]?[0-9.eE+-]+,[+-]?[0-9.eE+-]+)$)"}},
              "a Blinn-Phong point light at x,y,z, or off (the default)"),
        query("intensity", colour(), "the point light's colour (grey or r,g,b)"),
        query("specular", colour(), "the point light's specular colour (grey or r,g,b)"),
        query("hardness", decimal(), "Blinn-Phong exponent, 1..10000"),
        query("ambient", colour(), "constant ambient light (grey or r,g,b)"),
        query("env_strength", decimal(), "scale of the probe's irradiance"),
    };
    return all;
}

const ParameterSpec& probeIdParameter() {
    static const ParameterSpec id{
        "id",
        "path",
        {{"type", "string"}, {"pattern", "^[0-9a-f]{64}$"}},
        "the probe's id: the SHA-256 of its image bytes (six faces: of px..nz concatenated)",
        true};
    return id;
}

}  // namespace probe::server
