#include "http/app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>

#include "http/access_log.h"
#include "http/errors.h"
#include "http/replies.h"
#include "http/route_table.h"

#ifndef PROBE_SOURCE_DIR
#define PROBE_SOURCE_DIR ""
#endif

namespace probe::server {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// When the request this worker thread serves had its headers in (read by the logger; httplib
// runs a request's routing, handler and logger on one thread).
thread_local Clock::time_point tlsRequestStart{};

// Keep-alive as the Keep-Alive header states it (the transport enforces both).
constexpr unsigned kKeepAliveRequests = 1000;
constexpr unsigned kKeepAliveIdleS = 5;

fs::path executableDir() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe.parent_path();
}

fs::path resolveWebRoot(const ServerOptions& options) {
    if (!options.webRoot.empty()) return fs::absolute(options.webRoot);
    fs::path bin = executableDir();
    std::vector<fs::path> candidates = {fs::path(PROBE_SOURCE_DIR)};
    if (!bin.empty()) {
        candidates.push_back(bin / ".." / "share" / "probe-lighting");
        candidates.push_back(bin / "..");
        candidates.push_back(bin);
    }
    return StaticFiles::findRoot(candidates);
}

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::size_t pos = 0;
    while (pos <= text.size()) {
        std::size_t end = std::min(text.find(',', pos), text.size());
        std::string item = text.substr(pos, end - pos);
        item.erase(0, item.find_first_not_of(" \t"));
        item.erase(item.find_last_not_of(" \t") + 1);
        if (!item.empty()) out.push_back(item);
        pos = end + 1;
    }
    return out;
}

std::string allowHeader(const std::string& methods) { return methods + ", OPTIONS"; }

}  // namespace

App::App(const ServerOptions& options, PreviewRenderer* renderer)
    : options_(options),
      cache_(CacheConfig{options.cacheDir, options.cacheMb << 20, options.diskCacheMb << 20,
                         options.cache, options.cacheTtlS}),
      service_(cache_, metrics_,
               ServiceConfig{options.maxPixels, options.queue, computeThreads(options),
                             options.debugComputeDelayMs, options.pixelBudgetMb << 20,
                             options.deadlineS * 1000},
               renderer),
      statics_(resolveWebRoot(options)) {
    cache_.disk().setDebugWriteDelayMs(options.debugDiskWriteDelayMs);
    if (const std::string& fail = options.debugDiskFail; fail != "none")
        cache_.disk().setDebugFailure(fail == "bytes"    ? "bytes/"
                                      : fail == "result" ? "result/"
                                      : fail == "record" ? "probe/"
                                                         : "",
                                      fail == "folder");
    // One log line per change of the store's health, not one per request.
    const std::string backend(cache_.store().backend());
    cache_.store().setStateListener([backend](bool ok, const std::string& why) {
        if (ok) {
            logLine({{"level", "info"},
                     {"msg", backend == "disk" ? "cache writes work again"
                                               : "cache store reachable again"},
                     {"backend", backend}});
        } else {
            logLine({{"level", "warning"},
                     {"msg", backend == "disk" ? "cache writes failing" : "cache store unreachable"},
                     {"backend", backend},
                     {"error", why}});
        }
    });
    configure();
    addRoutes();
}

bool App::serve(const ReceivedRequest& request, ResponseSink& sink) {
    tlsRequestStart = request.headersAt == Clock::time_point{} ? Clock::now() : request.headersAt;
    return server_.serve(request, sink);
}

std::string App::refusalAnswer(ReadRefusal refusal) {
    const Refusal r = refusalOf(refusal);
    metrics_.inc("probe_http_refused_total", {{"reason", r.label}});
    return refusalResponse(r);
}

TransportStats App::transportStats() const {
    return transportStats_ ? transportStats_() : TransportStats{};
}

void App::configure() {
    // Sockets, threads, timeouts and keep-alive are the transport's; httplib parses and routes.
    server_.set_payload_max_length(options_.maxUploadMb << 20);
    server_.set_keep_alive_max_count(kKeepAliveRequests);  // the Keep-Alive header's numbers
    server_.set_keep_alive_timeout(kKeepAliveIdleS);
    // CORS: '*' for every origin (the default), or the request's Origin echoed when it is in
    // the --cors-origins allow-list (nothing for other origins, so browsers refuse them).
    const std::vector<std::string> origins = splitList(options_.corsOrigins);
    const bool anyOrigin = std::find(origins.begin(), origins.end(), "*") != origins.end();
    httplib::Headers defaults = {
        {"Access-Control-Expose-Headers", "ETag, Location, Retry-After, X-Probe-Id, X-Probe-Cache, X-Probe-Stored"},
    };
    if (anyOrigin) defaults.emplace("Access-Control-Allow-Origin", "*");
    server_.set_default_headers(defaults);
    server_.set_pre_routing_handler(
        [origins, anyOrigin](const httplib::Request& req, httplib::Response& res) {
            if (!anyOrigin) {
                res.set_header("Vary", "Origin");
                const std::string origin = req.get_header_value("Origin");
                if (!origin.empty() &&
                    std::find(origins.begin(), origins.end(), origin) != origins.end())
                    res.set_header("Access-Control-Allow-Origin", origin);
            }
            return httplib::Server::HandlerResponse::Unhandled;
        });
    // Responses httplib makes itself (400 for a request line it cannot parse, 404 unrouted)
    // get the same JSON body as ours.
    server_.set_error_handler(
        httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
            if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
            switch (res.status) {
                case 400:
                    sendError(res, 400, "bad_request", "malformed request");
                    break;
                case 404:
                    sendError(res, 404, "not_found", "no such resource");
                    break;
                case 405:
                    sendError(res, 405, "method_not_allowed", "method not allowed");
                    break;
                case 413:
                    sendError(res, 413, "payload_too_large",
                              "the request body is larger than the server accepts");
                    break;
                case 414:
                    sendError(res, 414, "uri_too_long", "the request target is too long");
                    break;
                default:
                    sendError(res, res.status, "error", "request failed");
            }
            return httplib::Server::HandlerResponse::Handled;
        }));
    server_.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "unexpected failure";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            sendError(res, 500, kInternalCode, what);
        });
    server_.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
        logRequest(req, res);
    });
}

void App::addRoutes() {
    using httplib::Request;
    using httplib::Response;
    // The table's routes, then for each of its paths 405 (with Allow) for the other methods.
    // A query key the route does not take is refused before its handler runs: a typo such as
    // `fram=paper` would otherwise be an answer in another frame.
    for (const RouteSpec& route : routeTable()) {
        const RouteSpec* spec = &route;
        if (route.handleBody) {
            server_.Post(route.pattern,
                         [this, spec](const Request& req, Response& res,
                                      const httplib::ContentReader& read) {
                             if (knownQuery(*spec, req, res)) (this->*spec->handleBody)(req, res, read);
                         });
        } else if (route.method == "POST") {
            server_.Post(route.pattern, [this, spec](const Request& req, Response& res) {
                if (knownQuery(*spec, req, res)) (this->*spec->handle)(req, res);
            });
        } else {
            server_.Get(route.pattern, [this, spec](const Request& req, Response& res) {
                if (knownQuery(*spec, req, res)) (this->*spec->handle)(req, res);
            });
        }
    }
    for (const RouteSpec& route : routeTable()) {
        const std::string allow = allowHeader(allowedMethodsOf(route.pattern));
        auto notAllowed = [allow](const Request& req, Response& res) {
            res.set_header("Allow", allow);
            sendError(res, 405, "method_not_allowed",
                      req.method + " is not allowed here; use " + allow);
        };
        if (allow.find("GET") == std::string::npos) server_.Get(route.pattern, notAllowed);
        if (allow.find("POST") == std::string::npos) server_.Post(route.pattern, notAllowed);
        server_.Put(route.pattern, notAllowed);
        server_.Patch(route.pattern, notAllowed);
        server_.Delete(route.pattern, notAllowed);
    }
    // CORS preflight on every path.
    server_.Options(".*", [](const Request& req, Response& res) {
        const std::string methods = allowedMethods(req.path);
        const std::string allow = allowHeader(methods.empty() ? "GET, HEAD" : methods);
        res.status = 204;
        res.set_header("Allow", allow);
        res.set_header("Access-Control-Allow-Methods", allow);
        res.set_header("Access-Control-Allow-Headers",
                       "Content-Type, If-None-Match, Authorization");
        res.set_header("Access-Control-Max-Age", "86400");
    });

    // Everything else: the web page and its files, GET only.
    server_.Get("/.*", [this](const Request& req, Response& res) { serveStatic(req, res); });
    auto otherMethods = [this](const Request& req, Response& res) {
        if (statics_.resolve(req.path)) {
            res.set_header("Allow", "GET, HEAD, OPTIONS");
            sendError(res, 405, "method_not_allowed", req.method + " is not allowed here");
        } else {
            sendError(res, 404, "not_found", "no such resource: " + req.path);
        }
    };
    server_.Post("/.*", otherMethods);
    server_.Put("/.*", otherMethods);
    server_.Patch("/.*", otherMethods);
    server_.Delete("/.*", otherMethods);
}

bool App::knownQuery(const RouteSpec& route, const httplib::Request& req, httplib::Response& res) {
    const std::vector<std::string> unknown = unknownQueryKeys(route, req.params);
    if (unknown.empty()) return true;
    sendError(res, 400, "unknown_parameter", unknownParameterMessage(route, unknown));
    return false;
}

void App::serveStatic(const httplib::Request& req, httplib::Response& res) {
    auto file = statics_.resolve(req.path);
    if (!file) {
        sendError(res, 404, "not_found",
                  req.path == "/" ? "the web page is not installed (no web/index.html)"
                                  : "no such resource");
        return;
    }
    std::ifstream in(file->path, std::ios::binary);
    std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) {
        sendError(res, 500, kInternalCode, "cannot read a static file");
        return;
    }
    const std::string etag = quotedEtag(body);
    res.set_header("ETag", etag);
    res.set_header("Cache-Control", "no-cache");
    if (req.has_header("If-None-Match") &&
        etagMatches(req.get_header_value("If-None-Match"), etag)) {
        res.status = 304;
        return;
    }
    res.set_content(body, file->contentType);
}

void App::logRequest(const httplib::Request& req, const httplib::Response& res) {
    double secs = 0.0;
    if (tlsRequestStart != Clock::time_point{}) {
        secs = std::chrono::duration<double>(Clock::now() - tlsRequestStart).count();
        tlsRequestStart = {};
    }
    const std::string route = routeLabel(req.path);
    const std::string status = std::to_string(res.status);
    metrics_.inc("probe_http_requests_total",
                 {{"route", route}, {"method", req.method}, {"status", status}});
    metrics_.observe("probe_http_request_duration_seconds", {{"route", route}}, secs);
    if (!options_.accessLog && res.status < 500) return;  // 5xx lines are always written
    nlohmann::json line = {{"level", res.status >= 500 ? "error" : "info"},
                           {"msg", "request"},
                           {"method", req.method},
                           {"path", req.path},
                           {"status", res.status},
                           {"bytes", res.body.size()},
                           {"ms", std::round(secs * 1e5) / 100.0},
                           {"remote", req.remote_addr}};
    if (auto q = req.target.find('?'); q != std::string::npos)
        line["query"] = redactQuery(std::string_view(req.target).substr(q + 1));
    if (res.has_header("X-Probe-Cache")) line["cache"] = res.get_header_value("X-Probe-Cache");
    if (res.has_header("X-Probe-Id")) line["id"] = res.get_header_value("X-Probe-Id");
    logLine(std::move(line));
}

}  // namespace probe::server
