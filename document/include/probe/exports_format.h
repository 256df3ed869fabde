// The bytes served for each `format` of GET /v1/probes/{id} and `probe-sh --format`:
//   json      the probe document (document.h), application/json
//   threejs   a three.js Object3D JSON of a LightProbe (ObjectLoader.parse), with the flat `sh`
//             array (sh.fromArray) and `intensity` at the top level too, application/json
//   unity     the SphericalHarmonicsL2 coefficients and the seven ShadeSH9 constants,
//             application/json
//   gltf      a glTF root fragment declaring one EXT_lights_image_based light, application/json
//   glsl      GLSL ES 3.00 source of `vec3 probeIrradiance(vec3 n)`, text/plain
//   filament  the 27 floats of Filament's IndirectLight::Builder::irradiance(3, sh), the
//             intensity and exposure they assume, and the rotation for cmgen skyboxes,
//             application/json
// The numbers and their conventions are those of core's exports.h; docs/exports.md explains them.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include <vector>

#include "probe/exports.h"
#include "probe/probe.h"

namespace probe {

enum class ExportFormat { Json, ThreeJs, Unity, Gltf, Glsl, Filament };

std::string_view exportFormatName(ExportFormat format);  // "json", "threejs", ...
std::optional<ExportFormat> parseExportFormat(std::string_view name);
// Every format, in the order of kExportFormatNames.
const std::vector<ExportFormat>& exportFormats();
constexpr const char* kExportFormatNames = "json|threejs|unity|gltf|glsl|filament";

struct ExportBody {
    std::string contentType;  // for the Content-Type header
    std::string body;         // ends with a newline
};

// What the server answers and probe-sh prints. `result` is any result of analyze*, in the frame
// it was computed in (the exports convert from result.frame themselves; only `glsl` and `json`
// follow it). `id` is the probe id (the document's `id`).
ExportBody renderExport(const ProbeResult& result, const std::string& id, ExportFormat format);
// The same for a format name; throws Error(BadParameter, "bad_parameter") for an unknown name.
ExportBody renderExport(const ProbeResult& result, const std::string& id, std::string_view format);

// The json format's body, built once and carrying its own time: `result.timings.jsonMs` is set
// to the time the document took to build as JSON (its text, which must carry that figure, is
// written after; the rest of timings_ms as in `result`).
ExportBody renderTimedDocument(ProbeResult& result, const std::string& id);

// The JSON values inside the bodies (for tests and for embedding).
nlohmann::json threeJsJson(const ThreeJsExport& e, const std::string& id, int order);
nlohmann::json unityJson(const UnityExport& e, const std::string& id, int order);
nlohmann::json gltfJson(const GltfExport& e, const std::string& id, int order);
nlohmann::json filamentJson(const FilamentExport& e, const std::string& id, int order);
std::string glslSource(const GlslExport& e, const std::string& id);

}  // namespace probe
