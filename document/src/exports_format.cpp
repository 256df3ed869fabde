#include "probe/exports_format.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "probe/document.h"
#include "probe/error.h"
#include "probe/elapsed.h"
#include "probe/sh_rotation.h"
#include "json_vector.h"

namespace probe {

namespace {

using nlohmann::json;

using detail::vec3;
json vec4(glm::dvec4 v) { return json::array({v.x, v.y, v.z, v.w}); }

json coefficientRows(const ExportCoefficients& c) {
    json a = json::array();
    for (const auto& v : c) a.push_back(vec3(v));
    return a;
}

json flat(const ExportCoefficients& c) {
    json a = json::array();
    for (const auto& v : c)
        for (int i = 0; i < 3; ++i) a.push_back(v[i]);
    return a;
}

// A UUID-shaped string derived from the probe id, so that the same probe exports the same bytes.
std::string uuidFor(const std::string& id) {
    const std::string h = sha256Hex("probe-lighting LightProbe " + id);
    return h.substr(0, 8) + "-" + h.substr(8, 4) + "-" + h.substr(12, 4) + "-" + h.substr(16, 4) +
           "-" + h.substr(20, 12);
}

// A GLSL float literal: 9 significant digits (float round trip), always with '.' or an exponent.
std::string glslFloat(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

std::string glslMatrix(const char* name, const glm::dmat4& m) {
    std::string s = "const highp mat4 ";
    s += name;
    s += " = mat4(";
    for (int column = 0; column < 4; ++column) {
        s += "\n    ";
        for (int row = 0; row < 4; ++row) {
            s += glslFloat(m[column][row]);
            if (column < 3 || row < 3) s += row < 3 ? ", " : ",";
        }
    }
    s += ");\n";
    return s;
}

ExportBody jsonBody(const json& j) { return {"application/json", j.dump(2) + "\n"}; }

}  // namespace

std::string_view exportFormatName(ExportFormat format) {
    switch (format) {
        case ExportFormat::Json:
            return "json";
        case ExportFormat::ThreeJs:
            return "threejs";
        case ExportFormat::Unity:
            return "unity";
        case ExportFormat::Gltf:
            return "gltf";
        case ExportFormat::Glsl:
            return "glsl";
        case ExportFormat::Filament:
            return "filament";
    }
    return "json";
}

const std::vector<ExportFormat>& exportFormats() {
    static const std::vector<ExportFormat> all = {ExportFormat::Json, ExportFormat::ThreeJs,
                                                  ExportFormat::Unity, ExportFormat::Gltf,
                                                  ExportFormat::Glsl, ExportFormat::Filament};
    return all;
}

std::optional<ExportFormat> parseExportFormat(std::string_view name) {
    for (ExportFormat f : exportFormats())
        if (exportFormatName(f) == name) return f;
    return std::nullopt;
}

// Object3D.toJSON's layout for a LightProbe (three.js r187: ObjectLoader.parse builds
// `new LightProbe(new SphericalHarmonics3().fromArray(object.sh), object.intensity)`); `sh` and
// `intensity` are repeated at the top for sh.fromArray(json.sh) and for the LightProbe.fromJSON
// of three.js releases that had it (it read json.sh and json.intensity).
json threeJsJson(const ThreeJsExport& e, const std::string& id, int order) {
    const json sh = flat(e.coefficients);
    return {
        {"metadata", {{"version", 4.7}, {"type", "Object"}, {"generator", "probe-lighting"}}},
        {"object",
         {{"uuid", uuidFor(id)},
          {"type", "LightProbe"},
          {"name", "probe " + id},
          {"layers", 1},
          {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}},
          {"up", {0, 1, 0}},
          {"color", 0xffffff},
          {"intensity", 1},
          {"sh", sh}}},
        {"sh", sh},
        {"intensity", 1},
        {"probe",
         {{"id", id},
          {"order", order},
          {"frame", "threejs"},
          {"convention",
           "THREE.SphericalHarmonics3 coefficients: radiance L_lm, k = l*l + l + m, no "
           "Condon-Shortley phase, three.js world frame; sh.getIrradianceAt(n) = E(n)"}}},
    };
}

json unityJson(const UnityExport& e, const std::string& id, int order) {
    return {
        {"probe", id},
        {"order", order},
        {"frame", "unity"},
        {"frame_map", "unity (x, y, z) = threejs (x, y, -z) = paper (-x, y, -z)"},
        {"color_space", "linear"},
        {"evaluates",
         "ShadeSH9(float4(n, 1)) = dot(SHA, (n, 1)) + dot(SHB, n.xyzz * n.yzzx) + "
         "SHC.rgb * (n.x^2 - n.y^2) = E(n)/pi"},
        {"unity_SHAr", vec4(e.SHAr)},
        {"unity_SHAg", vec4(e.SHAg)},
        {"unity_SHAb", vec4(e.SHAb)},
        {"unity_SHBr", vec4(e.SHBr)},
        {"unity_SHBg", vec4(e.SHBg)},
        {"unity_SHBb", vec4(e.SHBb)},
        {"unity_SHC", vec4(e.SHC)},
        {"sphericalHarmonicsL2", coefficientRows(e.sphericalHarmonicsL2)},
        {"sphericalHarmonicsL2_convention",
         "SphericalHarmonicsL2[channel, k] = rows[k][channel]: radiance L_lm with "
         "Condon-Shortley phase (Sloan's basis), Unity frame"},
    };
}

json gltfJson(const GltfExport& e, const std::string& id, int order) {
    json light = {
        {"name", "probe " + id},
        {"intensity", 1.0},
        {"rotation", {0.0, 0.0, 0.0, 1.0}},
        {"irradianceCoefficients", coefficientRows(e.irradianceCoefficients)},
        {"extras",
         {{"probe", id},
          {"order", order},
          {"frame", "babylon"},
          {"frame_map",
           "babylon (x, y, z) = gltf (-x, y, z) = paper (x, y, z): Babylon.js's "
           "left-handed world, where its glTF loader puts glTF (x, y, z) at (-x, y, z)"},
          {"convention",
           "irradiance E_lm = A_l L_lm (A = pi, 2pi/3, pi/4), Condon-Shortley phase, "
           "k = l*l + l + m, babylon frame; E(n) = sum_k E_k Y_k(n) at the Babylon world normal; "
           "diffuse radiance = albedo E(n)/pi (Babylon.js reading)"},
          {"missing",
           "specularImages and specularImageSize (required by the extension) are not produced"}}},
    };
    // A glTF 2.0 file (`asset` is required) whose one scene, the default, holds the light.
    return {
        {"asset", {{"version", "2.0"}, {"generator", "probe-lighting (" + id + ")"}}},
        {"extensionsUsed", {"EXT_lights_image_based"}},
        {"extensions", {{"EXT_lights_image_based", {{"lights", json::array({light})}}}}},
        {"scene", 0},
        {"scenes", json::array({{{"extensions", {{"EXT_lights_image_based", {{"light", 0}}}}}}})},
    };
}

namespace {

// A 3x3 matrix as Filament's mat3f takes it (and gl-matrix's mat3 in JS): nine floats, column
// by column.
json columnMajor(const glm::dmat3& m) {
    json a = json::array();
    for (int column = 0; column < 3; ++column)
        for (int row = 0; row < 3; ++row) a.push_back(m[column][row]);
    return a;
}

}  // namespace

json filamentJson(const FilamentExport& e, const std::string& id, int order) {
    return {
        {"probe", id},
        {"order", order},
        {"frame", "filament"},
        {"frame_map",
         "filament (x, y, z) = threejs (x, y, z) = paper (-x, y, z): Filament's world space "
         "(right-handed, +Y up), where its shader evaluates the SH at the world normal"},
        {"bands", 3},
        {"irradiance_sh", flat(e.irradiance)},
        {"irradiance_sh_convention",
         "IndirectLight::Builder::irradiance(3, sh) with sh[k] = (v[3k], v[3k+1], v[3k+2]) "
         "(JS: irradianceSh(3, v)): sh_k = L_k A_l / pi times the constant of Y_k's polynomial, "
         "k = l*l + l + m; Filament's shader shows albedo * intensity * exposure * E(n)/pi at a "
         "world normal n (times 1 - E_spec, the specular energy of the material)"},
        {"radiance_sh", flat(e.radiance)},
        {"radiance_sh_convention",
         "IndirectLight::Builder::radiance(3, sh) (C++; the JS builder has no radiance): the "
         "radiance L_lm with the Condon-Shortley phase (k = 1, 3, 5, 7 negated), filament frame"},
        {"intensity", 1.0},
        {"exposure", 1.0},
        {"exposure_convention",
         "unit scale: IndirectLight intensity(1) (Filament's default is 30000) and a camera "
         "exposure of 1: camera->setExposure(1.0f) in C++, camera.setExposureDirect(1) in JS "
         "(an argument e gives an exposure of 1/e in both: pass 1/x for another exposure x)"},
        {"rotation", columnMajor(glm::dmat3(1.0))},
        {"rotation_convention",
         "IndirectLight rotation(R) (mat3f, column-major) shows E(R^-1 n); these coefficients "
         "need none"},
        {"cmgen",
         {{"rotate", -90},
          {"rotation", columnMajor(rotationAboutY(-90.0))},
          {"convention",
           "Filament's cmgen with its defaults (it mirrors the image, and it windows its SH) "
           "puts an equirect image in a world that is our threejs frame turned by -90 degrees "
           "about +Y: to light a scene whose skybox cmgen made from the same image, pass this "
           "rotation to the IndirectLight, or ask for the probe with rotate=-90 "
           "(frame=threejs)"}}},
    };
}

namespace {

// ---- sun=1: each export gains its tool's directional light and holds the residual SH ----

// A column-major Object3D matrix placing an object at `position`.
json translation(glm::dvec3 p) { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, p.x, p.y, p.z, 1}; }

json threeJsSunJson(const ThreeJsExport& residual, const std::optional<ThreeJsSunExport>& sun,
                    const std::string& id, int order, const std::string& reason) {
    json body = threeJsJson(residual, id, order);
    body["probe"]["residual"] =
        "the LightProbe holds the residual SH: the probe with the sun's texels replaced by the sky";
    if (!sun) {
        body["sun"] = nullptr;
        body["probe"]["sun_reason"] = reason;
        return body;
    }
    const glm::dvec3 c = sun->light.colour;
    // Object3D.toJSON writes Color.getHex(): 8-bit sRGB of the linear colour (IEC 61966-2-1).
    const auto channel = [](double v) {
        v = std::clamp(v, 0.0, 1.0);
        const double srgb = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
        return std::uint32_t(std::lround(srgb * 255.0));
    };
    json light = {
        {"uuid", uuidFor(id + " sun")},
        {"type", "DirectionalLight"},
        {"name", "sun of probe " + id},
        {"layers", 1},
        {"matrix", translation(sun->position)},
        {"up", {0, 1, 0}},
        {"color", (channel(c.x) << 16) | (channel(c.y) << 8) | channel(c.z)},
        {"intensity", sun->light.intensity},
        {"castShadow", true},
    };
    json probeObject = body["object"];
    body["object"] = {{"uuid", uuidFor(id + " group")},
                      {"type", "Group"},
                      {"name", "probe " + id + " lighting"},
                      {"layers", 1},
                      {"matrix", translation(glm::dvec3(0.0))},
                      {"up", {0, 1, 0}},
                      {"children", json::array({probeObject, light})}};
    body["sun"] = {{"position", vec3(sun->position)},
                   {"direction", vec3(sun->position)},
                   {"color", vec3(c)},
                   {"intensity", sun->light.intensity},
                   {"irradiance", vec3(c * sun->light.intensity)},
                   {"convention",
                    "THREE.DirectionalLight: position = direction toward the sun (target at the "
                    "origin), color * intensity = the irradiance it gives a surface facing it; "
                    "`color` is linear and exact here (light.color.setRGB(...color)), the "
                    "object's hex colour is its 8-bit sRGB, as Object3D.toJSON writes it"}};
    return body;
}

json gltfSunJson(const GltfExport& residual, const std::optional<GltfSunExport>& sun,
                 const std::string& id, int order, const std::string& reason) {
    json body = gltfJson(residual, id, order);
    json& light = body["extensions"]["EXT_lights_image_based"]["lights"][0];
    light["extras"]["residual"] =
        "the residual SH: the probe with the sun's texels replaced by the sky";
    if (!sun) {
        light["extras"]["sun"] = nullptr;
        light["extras"]["sun_reason"] = reason;
        return body;
    }
    body["extensionsUsed"].push_back("KHR_lights_punctual");
    body["extensions"]["KHR_lights_punctual"] = {
        {"lights",
         json::array({{{"name", "sun of probe " + id},
                       {"type", "directional"},
                       {"color", vec3(sun->light.colour)},
                       {"intensity", sun->light.intensity},
                       {"extras",
                        {{"direction", vec3(sun->direction)},
                         {"irradiance", vec3(sun->light.colour * sun->light.intensity)},
                         {"convention",
                          "directional light along the node's -Z; the node's +Z points "
                          "toward the sun (glTF frame); color * intensity = the irradiance "
                          "on a surface facing it, in the probe's units"}}}}})}};
    body["nodes"] = json::array({{{"name", "sun of probe " + id},
                                  {"rotation", vec4(sun->rotation)},
                                  {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}});
    body["scenes"][0]["nodes"] = json::array({0});
    return body;
}

json unitySunJson(const UnityExport& residual, const std::optional<UnitySunExport>& sun,
                  const std::string& id, int order, const std::string& reason) {
    json body = unityJson(residual, id, order);
    body["residual"] =
        "the SH constants are the residual: the probe with the sun's texels replaced by the sky";
    if (!sun) {
        body["sun"] = nullptr;
        body["sun_reason"] = reason;
        return body;
    }
    body["sun"] = {{"direction", vec3(sun->direction)},
                   {"forward", vec3(sun->forward)},
                   {"color", vec3(sun->light.colour)},
                   {"intensity", sun->light.intensity},
                   {"convention",
                    "directional Light with transform.forward = forward (Unity frame), color * "
                    "intensity = irradiance / pi: Unity's diffuse shading, like ShadeSH9, leaves "
                    "out the 1/pi, so a white surface facing it shows irradiance / pi"}};
    return body;
}

json filamentSunJson(const FilamentExport& residual, const std::optional<FilamentSunExport>& sun,
                     const std::string& id, int order, const std::string& reason) {
    json body = filamentJson(residual, id, order);
    body["residual"] =
        "irradiance_sh and radiance_sh are the residual: the probe with the sun's texels replaced "
        "by the sky";
    if (!sun) {
        body["sun"] = nullptr;
        body["sun_reason"] = reason;
        return body;
    }
    body["sun"] = {{"type", "SUN"},
                   {"direction", vec3(sun->direction)},
                   {"toward_sun", vec3(sun->towardSun)},
                   {"color", vec3(sun->light.colour)},
                   {"intensity", sun->light.intensity},
                   {"illuminance", vec3(sun->light.colour * sun->light.intensity)},
                   {"convention",
                    "LightManager::Builder(LightManager::Type::SUN).direction(direction)"
                    ".color(color).intensity(intensity): direction is the way the light travels "
                    "(minus toward_sun, filament frame); color * intensity = the irradiance on a "
                    "surface facing it, in the probe's units, so that with the same exposure a "
                    "white Lambertian surface shows (residual E(n) + illuminance max(n . "
                    "toward_sun, 0)) / pi"}};
    return body;
}

}  // namespace

std::string glslSource(const GlslExport& e, const std::string& id) {
    const std::string frame(frameName(e.frame));
    std::string s;
    s += "// Irradiance of probe " + id + " (order " + std::to_string(e.order) + ", frame " +
         frame + "), GLSL ES 3.00.\n";
    s += "// E(n) = n^T M n with n = (x, y, z, 1) (Ramamoorthi & Hanrahan 2001, eq. 12-13): the\n";
    s += "// irradiance itself, NOT divided by pi; a white Lambertian surface shows E(n)/pi.\n";
    s +=
        "// `n`: unit normal in the " + frame + " frame. Matrices are column-major (GLSL order).\n";
    s += glslMatrix("probeMatrixR", e.matrices.r);
    s += glslMatrix("probeMatrixG", e.matrices.g);
    s += glslMatrix("probeMatrixB", e.matrices.b);
    s += "highp vec3 probeIrradiance(highp vec3 n) {\n";
    s += "    highp vec4 v = vec4(n, 1.0);\n";
    s += "    return vec3(dot(v, probeMatrixR * v), dot(v, probeMatrixG * v), dot(v, probeMatrixB "
         "* v));\n";
    s += "}\n";
    if (e.sun) {
        const auto v3 = [](glm::dvec3 v) {
            return "vec3(" + glslFloat(v.x) + ", " + glslFloat(v.y) + ", " + glslFloat(v.z) + ")";
        };
        s += "// sun=1: probeIrradiance is the residual (the probe with the sun's texels replaced "
             "by\n";
        s += "// the sky); the sun is a directional light toward sunDirection (unit, " + frame +
             " frame)\n";
        s += "// giving sunIrradiance to a surface facing it: E(n) = probeIrradiance(n) +\n";
        s += "// sunIrradiance * max(dot(n, sunDirection), 0.0), times a shadow term if you have "
             "one.\n";
        s += "const highp vec3 sunDirection = " + v3(e.sun->direction) + ";\n";
        s += "const highp vec3 sunIrradiance = " + v3(e.sun->irradiance) + ";\n";
    }
    return s;
}

namespace {

// sun=1: the exports of the residual with the extracted light.
ExportBody renderSunExport(const ProbeResult& result, const SunReport& report,
                           const std::string& id, ExportFormat format) {
    const RadianceSH residual = toFrame(report.residual, result.frame);  // to paper
    std::optional<SunLight> sun;
    if (report.sun)
        sun = SunLight{fromPaperFrame(report.sun->direction, result.frame), report.sun->irradiance};
    const int order = result.order;
    switch (format) {
        case ExportFormat::Json:
            return jsonBody(probeDocument(result, id));
        case ExportFormat::ThreeJs: {
            std::optional<ThreeJsSunExport> light;
            if (sun) light = threeJsSunExport(*sun);
            return jsonBody(
                threeJsSunJson(threeJsExport(residual), light, id, order, report.reason));
        }
        case ExportFormat::Unity: {
            std::optional<UnitySunExport> light;
            if (sun) light = unitySunExport(*sun);
            return jsonBody(unitySunJson(unityExport(residual), light, id, order, report.reason));
        }
        case ExportFormat::Gltf: {
            std::optional<GltfSunExport> light;
            if (sun) light = gltfSunExport(*sun);
            return jsonBody(gltfSunJson(gltfExport(residual), light, id, order, report.reason));
        }
        case ExportFormat::Glsl:
            return {"text/plain; charset=utf-8",
                    glslSource(sun ? glslExport(residual, result.frame, *sun)
                                   : glslExport(residual, result.frame),
                               id)};
        case ExportFormat::Filament: {
            std::optional<FilamentSunExport> light;
            if (sun) light = filamentSunExport(*sun);
            return jsonBody(
                filamentSunJson(filamentExport(residual), light, id, order, report.reason));
        }
    }
    throw Error(ErrorKind::Internal, "internal", "unhandled export format");
}

}  // namespace

ExportBody renderExport(const ProbeResult& result, const std::string& id, ExportFormat format) {
    if (result.sun) return renderSunExport(result, *result.sun, id, format);
    switch (format) {
        case ExportFormat::Json:
            return jsonBody(probeDocument(result, id));
        case ExportFormat::ThreeJs:
            return jsonBody(threeJsJson(threeJsExport(paperRadiance(result)), id, result.order));
        case ExportFormat::Unity:
            return jsonBody(unityJson(unityExport(paperRadiance(result)), id, result.order));
        case ExportFormat::Gltf:
            return jsonBody(gltfJson(gltfExport(paperRadiance(result)), id, result.order));
        case ExportFormat::Glsl:
            return {"text/plain; charset=utf-8",
                    glslSource(glslExport(paperRadiance(result), result.frame), id)};
        case ExportFormat::Filament:
            return jsonBody(filamentJson(filamentExport(paperRadiance(result)), id, result.order));
    }
    throw Error(ErrorKind::Internal, "internal", "unhandled export format");
}

ExportBody renderTimedDocument(ProbeResult& result, const std::string& id) {
    const auto start = std::chrono::steady_clock::now();
    json doc = probeDocument(result, id);
    result.timings.jsonMs = msSince(start);
    json& timings = doc["timings_ms"];
    timings["json"] = result.timings.jsonMs;
    timings["total"] = result.timings.totalMs();
    return jsonBody(doc);
}

ExportBody renderExport(const ProbeResult& result, const std::string& id, std::string_view format) {
    const auto f = parseExportFormat(format);
    if (!f)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "parameter format=" + std::string(format.substr(0, 64)) +
                        " is not allowed; use " + kExportFormatNames);
    return renderExport(result, id, *f);
}

}  // namespace probe
