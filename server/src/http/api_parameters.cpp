#include "http/api_parameters.h"

#include "probe/param_table.h"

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

// The OpenAPI form of a row of the parameter table that parses the query.
ParameterSpec fromTable(const ParamSpec& spec) {
    json schema;
    if (spec.isNumber()) {
        schema = {{"type", "number"}, {"maximum", spec.maximum},
                  {"default", std::stod(std::string(spec.defaultValue))}};
        schema[spec.exclusiveMinimum ? "exclusiveMinimum" : "minimum"] = spec.minimum;
    } else {
        json e = json::array();
        for (std::string_view v : spec.values) e.push_back(v);
        schema = {{"type", "string"}, {"enum", e}, {"default", spec.defaultValue}};
    }
    ParameterSpec p = query(std::string(spec.key), std::move(schema),
                            spec.removed.empty() ? std::string(spec.description)
                                                 : std::string(spec.removed));
    p.deprecated = !spec.removed.empty();
    return p;
}

}  // namespace

const std::vector<ParameterSpec>& probeParameters() {
    static const std::vector<ParameterSpec> all = [] {
        std::vector<ParameterSpec> out;
        for (const ParamSpec& spec : paramTable()) out.push_back(fromTable(spec));
        return out;
    }();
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
