// The query parameters of the API as the OpenAPI description states them: name, JSON Schema
// and meaning. The probe parameters are the rows of the table that parses them
// (document/param_table.h); the preview's are listed here beside their parser
// (render/probe_preview.h), and tests/server checks that every key listed is one it reads.
// A route refuses a query key it does not list (400 unknown_parameter).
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
    bool deprecated = false;  // a removed parameter, described so that its refusal is clear
};

// layout, order, frame, ... format: what POST /v1/probes and GET /v1/probes/{id} take.
const std::vector<ParameterSpec>& probeParameters();
// size, exposure, tonemap, background and the light: what preview.png takes.
const std::vector<ParameterSpec>& previewParameters();
// The `{id}` of /v1/probes/{id}...
const ParameterSpec& probeIdParameter();

}  // namespace probe::server
