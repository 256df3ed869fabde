#include "http/openapi.h"

#include <string>

#include "http/app.h"
#include "http/errors.h"
#include "http/route_table.h"

namespace probe::server {
namespace {

using nlohmann::json;

json ref(const std::string& component) { return {{"$ref", "#/components/schemas/" + component}}; }

json numbers(int count) {
    return {{"type", "array"},
            {"items", {{"type", "number"}}},
            {"minItems", count},
            {"maxItems", count}};
}

// The three 4x4 matrices of eq. 12, column-major, one per channel.
json matricesSchema() {
    return {{"type", "object"},
            {"required", {"r", "g", "b"}},
            {"properties", {{"r", numbers(16)}, {"g", numbers(16)}, {"b", numbers(16)}}}};
}

// The light that sun=1 takes out of the probe, and what is left of it (core/sun.h).
json sunSchemas(const json& rgbRows, const json& vec3) {
    const json matrices = matricesSchema();
    const json errors = {{"type", "object"},
                         {"required", {"max", "mean"}},
                         {"properties", {{"max", {{"type", "number"}}}, {"mean", {{"type", "number"}}}}}};
    return {
        {"Sun",
         {{"type", "object"},
          {"description", "the dominant light as a directional light, in the document's frame"},
          {"required", {"direction", "irradiance", "solid_angle", "angular_radius_deg", "texels"}},
          {"properties",
           {{"direction", vec3},
            {"irradiance", vec3},
            {"solid_angle", {{"type", "number"}, {"minimum", 0}}},
            {"angular_radius_deg", {{"type", "number"}, {"minimum", 0}}},
            {"texels", {{"type", "integer"}, {"minimum", 1}}}}}}},
        {"Residual",
         {{"type", "object"},
          {"description", "the SH of the probe without its sun"},
          {"required", {"coefficients", "irradiance", "matrices"}},
          {"properties", {{"coefficients", rgbRows}, {"irradiance", rgbRows}, {"matrices", matrices}}}}},
        {"SunStats",
         {{"type", "object"},
          {"description", "how the sun was looked for, why none was taken, the error of both models"},
          {"required", {"found"}},
          {"properties",
           {{"found", {{"type", "boolean"}}},
            {"reason", {{"type", "string"}}},
            {"peak_luminance", {{"type", "number"}}},
            {"median_luminance", {{"type", "number"}}},
            {"threshold", {{"type", "number"}}},
            {"criteria", {{"type", "object"}, {"additionalProperties", {{"type", "number"}}}}},
            {"errors",
             {{"type", "object"},
              {"properties", {{"sh_only", errors}, {"sun_plus_residual", errors}}}}}}}}},
    };
}

// What model=auto chose, and each candidate's irradiance error (core/model_choice.h).
json modelSchema(const json& vec3) {
    const json candidate = {
        {"type", "object"},
        {"required", {"order", "sun", "available", "irradiance_error"}},
        {"properties",
         {{"order", {{"enum", {1, 2}}}},
          {"sun", {{"type", "boolean"}}},
          {"available", {{"type", "boolean"}}},
          {"irradiance_error",
           {{"description", "worst channel; null: no dominant light for the sun candidate"},
            {"oneOf", {{{"type", "number"}, {"minimum", 0}}, {{"type", "null"}}}}}},
          {"by_channel", vec3},
          {"reason", {{"type", "string"}}}}}};
    return {
        {"type", "object"},
        {"description",
         "with model=auto: the smallest of order 1, order 2, order 2 + sun whose irradiance error "
         "is within max_error (else the most accurate, met false); the document is that model's"},
        {"required", {"chosen", "max_error", "met", "candidates", "normals", "reference"}},
        {"properties",
         {{"chosen",
           {{"type", "object"},
            {"required", {"order", "sun", "irradiance_error"}},
            {"properties",
             {{"order", {{"enum", {1, 2}}}},
              {"sun", {{"type", "boolean"}}},
              {"irradiance_error", {{"type", "number"}, {"minimum", 0}}}}}}},
          {"max_error", {{"type", "number"}, {"exclusiveMinimum", 0}, {"maximum", 1}}},
          {"met", {{"type", "boolean"}}},
          {"when_missed", {{"type", "string"}}},
          {"candidates",
           {{"type", "array"}, {"items", candidate}, {"minItems", 3}, {"maxItems", 3}}},
          {"irradiance_error", {{"type", "string"}}},
          {"normals", {{"type", "integer"}, {"minimum", 1}}},
          {"reference", {{"type", "object"}}},
          {"ms", {{"type", "number"}}}}}};
}

json components() {
    const json rgbRows = {
        {"type", "array"}, {"items", numbers(3)}, {"minItems", 4}, {"maxItems", 9}};
    const json vec3 = numbers(3);
    json all = {
        {"Error",
         {{"type", "object"},
          {"required", {"error"}},
          {"additionalProperties", false},
          {"properties",
           {{"error",
             {{"type", "object"},
              {"required", {"code", "message"}},
              {"additionalProperties", false},
              {"properties",
               {{"code", {{"type", "string"}, {"pattern", "^[a-z][a-z0-9_]*$"}}},
                {"message", {{"type", "string"}, {"minLength", 1}}}}}}}}}}},
        {"ProbeDocument",
         {{"type", "object"},
          {"required",
           {"id", "layout", "layout_guessed", "width", "height", "order", "frame", "coefficients",
            "irradiance", "matrices", "stats", "exposure", "timings_ms"}},
          {"properties",
           {{"id", {{"type", "string"}, {"pattern", "^[0-9a-f]{64}$"}}},
            {"layout",
             {{"enum", {"equirect", "angular", "mirrorball", "cross", "strip", "faces"}}}},
            {"layout_guessed", {{"type", "boolean"}}},
            {"width", {{"type", "integer"}, {"minimum", 1}}},
            {"height", {{"type", "integer"}, {"minimum", 1}}},
            {"order", {{"enum", {1, 2}}}},
            {"frame", {{"enum", {"threejs", "paper"}}}},
            {"basis", {{"type", "string"}}},
            {"coefficients", rgbRows},
            {"irradiance", rgbRows},
            {"matrices", matricesSchema()},
            {"stats",
             {{"type", "object"},
              {"required", {"solid_angle_sum"}},
              {"properties",
               {{"min", vec3},
                {"max", vec3},
                {"mean", vec3},
                {"dominant_direction", vec3},
                {"solid_angle_sum", {{"type", "number"}}},
                {"sun", ref("SunStats")}}}}},
            {"sun",
             {{"description", "with sun=1: the light taken out, or null (why: stats.sun.reason)"},
              {"oneOf", {ref("Sun"), {{"type", "null"}}}}}},
            {"residual",
             {{"description", "with sun=1 and a sun found: the SH of the rest"},
              {"oneOf", {ref("Residual"), {{"type", "null"}}}}}},
            {"model", modelSchema(vec3)},
            {"rotation",
             {{"type", "object"},
              {"description", "with rotate=DEG: the turn applied to the environment"},
              {"required", {"axis", "degrees", "matrix"}},
              {"properties",
               {{"axis", {{"const", "+Y"}}},
                {"degrees", {{"type", "number"}, {"minimum", -360}, {"maximum", 360}}},
                {"convention", {{"type", "string"}}},
                {"matrix", {{"type", "array"}, {"items", numbers(3)}, {"minItems", 3}, {"maxItems", 3}}}}}}},
            {"precision",
             {{"const", "double"},
              {"description",
               "with precision=double: the projection was summed in double lanes (absent: "
               "float lanes, the default)"}}},
            {"stored",
             {{"const", false},
              {"description",
               "only in the answer to an upload that the server could not store (200, "
               "X-Probe-Stored: false): the document was computed but the probe is not kept"}}},
            {"exposure",
             {{"type", "object"},
              {"required", {"statistic", "target", "ev"}},
              {"properties",
               {{"statistic", {{"enum", {"mean", "p95", "max"}}}},
                {"target", {{"type", "number"}}},
                {"ev", {{"type", "number"}}},
                {"normalized", {{"type", "boolean"}}},
                {"normalization_scale", {{"type", "number"}}}}}}},
            {"timings_ms",
             {{"type", "object"},
              {"required", {"total"}},
              {"additionalProperties", {{"type", "number"}}}}}}}}},
        {"Export",
         {{"type", "object"},
          {"description", "an export for format=threejs, unity, gltf or filament (docs/exports.md)"},
          {"not", {{"required", {"coefficients", "matrices", "id"}}}}}},
        {"Health",
         {{"type", "object"},
          {"required", {"status", "cache", "renderer", "queue", "connections"}},
          {"properties",
           {{"status", {{"enum", {"ok", "degraded"}}}},
            {"cache", {{"type", "object"}, {"required", {"backend", "writable"}}}},
            {"renderer",
             {{"type", "string"},
              {"description",
               "the preview renderer: \"starting\" while it starts (in the background, just "
               "after the server listens; a preview asked meanwhile waits for it), then \"ok\", "
               "or \"unavailable: <why>\" (no EGL display, libprobe_render.so missing, "
               "--renderer none; previews then answer 503); \"on demand: not started\" with "
               "--renderer on-demand until the first preview; \"not built\" without a "
               "renderer"}}},
            {"queue",
             {{"type", "object"},
              {"required", {"pending", "running", "limit"}},
              {"properties",
               {{"pending", {{"type", "integer"}}},
                {"running", {{"type", "integer"}}},
                {"limit", {{"type", "integer"}}}}}}},
            {"connections",
             {{"type", "object"},
              {"required", {"open", "limit", "body_bytes", "body_budget_bytes"}},
              {"additionalProperties", {{"type", "integer"}, {"minimum", 0}}}}}}}}},
    };
    all.update(sunSchemas(rgbRows, vec3));
    return all;
}

// POST /v1/probes: the image bytes, or a multipart form with `probe` or the six faces.
json uploadBody() {
    const json bytes = {{"type", "string"}, {"contentMediaType", "application/octet-stream"}};
    json fields = {{"probe", bytes}};
    for (const char* face : {"px", "nx", "py", "ny", "pz", "nz"}) fields[face] = bytes;
    json content = json::object();
    content["application/octet-stream"] = {{"schema", bytes}};
    content["image/*"] = {{"schema", bytes}};
    content["multipart/form-data"] = {{"schema", {{"type", "object"}, {"properties", fields}}}};
    return {{"required", true}, {"content", content}};
}

json parameter(const ParameterSpec& p) {
    json out = {{"name", p.name},
                {"in", p.in},
                {"required", p.required},
                {"schema", p.schema},
                {"description", p.description}};
    if (p.deprecated) out["deprecated"] = true;
    return out;
}

json content(const ResponseSpec& r, const std::string& operationId) {
    json schema = r.schema.empty() ? json::object() : ref(r.schema);
    if (r.contentType == "image/png")
        schema = {{"type", "string"}, {"contentMediaType", "image/png"}};
    if (r.contentType == "text/plain") schema = {{"type", "string"}};
    json out = {{r.contentType, {{"schema", schema}}}};
    // GET /v1/probes/{id}: the document, or an export (JSON, or GLSL text).
    if (operationId == "getProbe" && r.status == 200) {
        out[r.contentType]["schema"] = {{"oneOf", {ref("ProbeDocument"), ref("Export")}}};
        out["text/plain"] = {{"schema", {{"type", "string"}}}};
    }
    if (operationId == "getOpenApi" && r.status == 200)
        out[r.contentType]["schema"] = {{"type", "object"}, {"required", {"openapi", "paths"}}};
    return out;
}

json responseHeaders(const ResponseSpec& r, const RouteSpec& route) {
    json h = json::object();
    const json text = {{"schema", {{"type", "string"}}}};
    if (r.status == 429 || r.status == 503) h["Retry-After"] = text;
    if (r.status == 201) h["Location"] = text;
    if (r.status == 405) h["Allow"] = text;
    if ((r.status == 200 || r.status == 201 || r.status == 304) &&
        route.path.rfind("/v1/", 0) == 0) {
        h["ETag"] = text;
        h["X-Probe-Id"] = text;
    }
    if (route.operationId == "uploadProbe" && (r.status == 200 || r.status == 201))
        h["X-Probe-Stored"] = {
            {"description",
             "true when the probe's image and record are durable (a 201 always); false when the "
             "store refused them: the document is answered (200, `stored: false`) but the probe "
             "is not kept"},
            {"schema", {{"enum", {"true", "false"}}}}};
    return h;
}

}  // namespace

json openApiDocument() {
    json paths = json::object();
    for (const RouteSpec& route : routeTable()) {
        json parameters = json::array();
        for (const ParameterSpec& p : route.parameters) parameters.push_back(parameter(p));
        json responses = json::object();
        for (const ResponseSpec& r : route.responses) {
            json response = {{"description", r.description}};
            if (!r.contentType.empty()) response["content"] = content(r, route.operationId);
            if (json h = responseHeaders(r, route); !h.empty()) response["headers"] = h;
            responses[std::to_string(r.status)] = response;
        }
        json operation = {{"operationId", route.operationId},
                          {"summary", route.summary},
                          {"responses", responses}};
        if (!parameters.empty()) operation["parameters"] = parameters;
        if (route.handleBody) operation["requestBody"] = uploadBody();
        // Uploads need the bearer token of --api-token when the server has one (else
        // nothing); every other route is open.
        operation["security"] = route.method == "POST"
                                    ? json::array({json::object(), {{"bearerToken", json::array()}}})
                                    : json::array();
        std::string method = route.method;
        for (char& c : method) c = char(c - 'A' + 'a');
        paths[route.path][method] = operation;
        if (route.method == "GET") {
            json head = operation;
            head["operationId"] = route.operationId + "Head";
            head["summary"] = route.summary + " (headers only)";
            for (auto& [status, response] : head["responses"].items()) response.erase("content");
            paths[route.path]["head"] = head;
        }
    }
    // A method a path does not list answers 405 with an Error body and Allow (the path's
    // methods and OPTIONS); OPTIONS answers the CORS preflight on every path.
    return {
        {"openapi", "3.1.0"},
        {"info",
         {{"title", "probe-server"},
          {"version", "1"},
          {"summary",
           "Light probe in, Ramamoorthi-Hanrahan SH irradiance (coefficients, 4x4 matrices) out"}}},
        {"jsonSchemaDialect", "https://spec.openapis.org/oas/3.1/dialect/base"},
        {"servers", {{{"url", "/"}, {"description", "the server this description came from"}}}},
        {"paths", paths},
        {"components",
         {{"schemas", components()},
          {"securitySchemes",
           {{"bearerToken",
             {{"type", "http"},
              {"scheme", "bearer"},
              {"description", "the token of probe-server --api-token (uploads only)"}}}}}}},
    };
}

void App::openapi(const httplib::Request&, httplib::Response& res) {
    static const std::string text = dumpJson(openApiDocument()) + "\n";
    res.set_header("Cache-Control", "no-cache");
    res.set_content(text, "application/json");
}

}  // namespace probe::server
