// The API in one table: each route's method, path, parameters and answers, and the App
// member that serves it. The routes httplib dispatches, the 404 and 405 answers (with Allow),
// the CORS preflight, the metrics' route label and the OpenAPI description (GET
// /openapi.json) all come from it.
#pragma once

#include <httplib.h>

#include <string>
#include <vector>

#include "http/api_parameters.h"

namespace probe::server {

class App;

struct ResponseSpec {
    int status;
    std::string description;
    std::string contentType;  // "application/json", "image/png", ...; empty: no body
    std::string schema;       // a component of the OpenAPI document ("Error", ...); may be empty
};

struct RouteSpec {
    std::string method;   // GET (HEAD too) or POST
    std::string path;     // OpenAPI path template, e.g. /v1/probes/{id}
    std::string pattern;  // the regular expression httplib matches the path with
    std::string operationId;
    std::string summary;
    std::vector<ParameterSpec> parameters;
    std::vector<ResponseSpec> responses;
    // The handler: one of the two is set (a body taken as received needs the reader form).
    void (App::*handle)(const httplib::Request&, httplib::Response&) = nullptr;
    void (App::*handleBody)(const httplib::Request&, httplib::Response&,
                            const httplib::ContentReader&) = nullptr;
};

const std::vector<RouteSpec>& routeTable();

// The query keys of `params` that `route` does not take, e.g. {"fram"}, in their order.
std::vector<std::string> unknownQueryKeys(const RouteSpec& route, const httplib::Params& params);
// The message of the 400 unknown_parameter answer for them, naming the keys the route takes.
std::string unknownParameterMessage(const RouteSpec& route, const std::vector<std::string>& keys);

// The methods the table has for a route pattern (besides OPTIONS), e.g. "GET, HEAD".
std::string allowedMethodsOf(const std::string& pattern);
// The methods a path of the table allows (besides OPTIONS), e.g. "GET, HEAD"; empty for a
// path no route matches.
std::string allowedMethods(const std::string& path);
// `route` label of a request path for metrics: a route's path template, "other" under /v1/,
// else "static" (ids never appear in labels).
std::string routeLabel(const std::string& path);

}  // namespace probe::server
