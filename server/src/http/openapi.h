// The OpenAPI 3.1 description of the API, built from the route table and the parameter
// tables: every route, parameter, status and body schema (GET /openapi.json).
#pragma once

#include <nlohmann/json.hpp>

namespace probe::server {

nlohmann::json openApiDocument();

}  // namespace probe::server
