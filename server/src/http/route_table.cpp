#include "http/route_table.h"

#include <algorithm>
#include <regex>

#include "http/app.h"

namespace probe::server {
namespace {

std::vector<ParameterSpec> join(std::vector<ParameterSpec> a, const std::vector<ParameterSpec>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

ResponseSpec error(int status, std::string description) {
    return {status, std::move(description), "application/json", "Error"};
}

const char* kExportTypes = "application/json, or text/plain for format=glsl";

}  // namespace

const std::vector<RouteSpec>& routeTable() {
    static const std::vector<RouteSpec> all = {
        {"POST",
         "/v1/probes",
         "/v1/probes",
         "uploadProbe",
         "Upload a light probe (the image bytes, a multipart field `probe`, or six fields px nx py "
         "ny pz nz)",
         probeParameters(),
         {{201, "a new probe: its document (Location names it)", "application/json",
           "ProbeDocument"},
          {200, "a probe already stored: its document", "application/json", "ProbeDocument"},
          error(400, "a bad or unknown parameter, an empty body or a missing multipart field"),
          error(401, "--api-token is set and the request does not carry it"),
          error(408, "the request did not arrive in time"),
          error(413, "the body is over --max-upload-mb, or the image over --max-pixels"),
          error(415, "not an image of a type this server reads, or a media type it does not take"),
          error(422, "an image of a type it reads that it cannot use: truncated or corrupt, "
                     "non-finite pixels, a shape that fits no layout"),
          error(429, "the work queue is full (Retry-After)"),
          error(503, "too many connections or request bodies at once (Retry-After)"),
          error(504, "the computation took longer than --deadline-s")},
         nullptr,
         &App::upload},
        {"GET",
         "/v1/probes/{id}/preview.png",
         R"(/v1/probes/([^/]+)/preview\.png)",
         "getPreview",
         "The rendered sphere (EGL) of a stored probe",
         join({probeIdParameter()}, join(probeParameters(), previewParameters())),
         {{200, "the preview", "image/png", ""},
          {304, "If-None-Match matched the ETag", "", ""},
          error(400, "a bad or unknown parameter, or a bad id"),
          error(404, "no such probe"),
          error(429, "the work queue is full (Retry-After)"),
          error(503, "no renderer"),
          error(504, "the render took longer than --deadline-s")},
         &App::preview,
         nullptr},
        {"GET",
         "/v1/probes/{id}",
         "/v1/probes/([^/]+)",
         "getProbe",
         "A stored probe with any parameters, or an export (format=)",
         join({probeIdParameter()}, probeParameters()),
         {{200, std::string("the probe document, or the export: ") + kExportTypes,
           "application/json", "ProbeDocument"},
          {304, "If-None-Match matched the ETag", "", ""},
          error(400, "a bad or unknown parameter, or a bad id"),
          error(404, "no such probe"),
          error(429, "the work queue is full (Retry-After)"),
          error(504, "the computation took longer than --deadline-s")},
         &App::getProbe,
         nullptr},
        {"GET",
         "/healthz",
         "/healthz",
         "getHealth",
         "Readiness: cache, renderer, queue, connections",
         {},
         {{200, "ok, or degraded (a cache that cannot be written or reached)", "application/json",
           "Health"},
          error(400, "an unknown query parameter (this route takes none)")},
         &App::healthz,
         nullptr},
        {"GET",
         "/metrics",
         "/metrics",
         "getMetrics",
         "Prometheus text exposition",
         {},
         {{200, "the metrics", "text/plain", ""},
          error(400, "an unknown query parameter (this route takes none)")},
         &App::metrics,
         nullptr},
        {"GET",
         "/openapi.json",
         "/openapi.json",
         "getOpenApi",
         "This description (OpenAPI 3.1)",
         {},
         {{200, "the OpenAPI document", "application/json", ""},
          error(400, "an unknown query parameter (this route takes none)")},
         &App::openapi,
         nullptr},
    };
    return all;
}

std::vector<std::string> unknownQueryKeys(const RouteSpec& route, const httplib::Params& params) {
    std::vector<std::string> unknown;
    for (const auto& param : params) {
        const std::string& key = param.first;  // a named variable: lambdas capture it
        const bool known = std::any_of(route.parameters.begin(), route.parameters.end(),
                                       [&](const ParameterSpec& p) {
                                           return p.in == "query" && p.name == key;
                                       });
        if (!known && std::find(unknown.begin(), unknown.end(), key) == unknown.end())
            unknown.push_back(key);
    }
    return unknown;
}

std::string unknownParameterMessage(const RouteSpec& route, const std::vector<std::string>& keys) {
    std::string named, accepted;
    for (const std::string& k : keys) named += (named.empty() ? "" : ", ") + k.substr(0, 64);
    for (const ParameterSpec& p : route.parameters)
        if (p.in == "query") accepted += (accepted.empty() ? "" : " ") + p.name;
    std::string message = std::string(keys.size() == 1 ? "unknown query parameter " :
                                                         "unknown query parameters ") +
                          named + " for " + route.method + " " + route.path;
    message += accepted.empty() ? "; it takes none" : "; it takes " + accepted;
    return message;
}

std::string allowedMethodsOf(const std::string& pattern) {
    std::string out;
    for (const RouteSpec& r : routeTable())
        if (r.pattern == pattern)
            out += (out.empty() ? "" : ", ") +
                   (r.method == "GET" ? std::string("GET, HEAD") : r.method);
    return out;
}

std::string allowedMethods(const std::string& path) {
    static const std::vector<std::pair<std::regex, std::string>> compiled = [] {
        std::vector<std::pair<std::regex, std::string>> out;
        for (const RouteSpec& r : routeTable())
            out.emplace_back(std::regex(r.pattern), allowedMethodsOf(r.pattern));
        return out;
    }();
    for (const auto& [re, allow] : compiled)
        if (std::regex_match(path, re)) return allow;
    return "";
}

std::string routeLabel(const std::string& path) {
    static const std::vector<std::pair<std::regex, std::string>> compiled = [] {
        std::vector<std::pair<std::regex, std::string>> out;
        for (const RouteSpec& r : routeTable()) out.emplace_back(std::regex(r.pattern), r.path);
        return out;
    }();
    for (const auto& [re, label] : compiled)
        if (std::regex_match(path, re)) return label;
    if (path.rfind("/v1/", 0) == 0) return "other";
    return "static";
}

}  // namespace probe::server
