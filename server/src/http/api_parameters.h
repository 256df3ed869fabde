// The query parameters of the API as the OpenAPI description states them: name, JSON Schema
// and meaning. The parsers stay the referee (document/params.h for the probe parameters,
// render/probe_preview.h for the preview's); tests/server checks that every key listed here is
// one they read and that every value listed is one they accept.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace probe::server {

struct ParameterSpec {
    std::string name;
    std::string in;  // "query", "path" or "header"
    nlohmann::json schema;
    std::string description;
    bool required = false;
};

// layout, order, frame, ... format: what POST /v1/probes and GET /v1/probes/{id} take.
const std::vector<ParameterSpec>& probeParameters();
// size, exposure, tonemap, background and the light: what preview.png takes.
const std::vector<ParameterSpec>& previewParameters();
// The `{id}` of /v1/probes/{id}...
const ParameterSpec& probeIdParameter();

}  // namespace probe::server
