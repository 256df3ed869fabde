#include "http_server.h"

#include <httplib.h>
#include <pthread.h>
#include <sys/socket.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "storage/cache.h"
#include "transport/connection.h"
#include "transport/idle_connections.h"
#include "transport/listener.h"
#include "service/metrics.h"
#include "probe/document.h"
#include "probe/error.h"
#include "service/service.h"
#include "http/static_files.h"

#ifndef PROBE_SOURCE_DIR
#define PROBE_SOURCE_DIR ""
#endif

namespace probe::server {

static sigset_t stopSignalSet() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    return set;
}

void blockStopSignals() {
    const sigset_t set = stopSignalSet();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Start of the request this worker thread serves: set before routing, read by the logger
// (httplib runs a request's routing, handler and logger on one thread).
thread_local Clock::time_point tlsRequestStart{};
// The connection this worker thread serves (its limiter learns where the headers end).
thread_local Connection* tlsConnection = nullptr;

// Keep-alive: requests per connection (nginx's keepalive_requests), how long a silent
// connection stays open, and how long a worker waits for a next request before it parks the
// connection with the idle ones (a client reading its answer and sending the next request
// back to back takes well under this; parking and resuming cost an epoll round trip).
constexpr unsigned kKeepAliveRequests = 1000;
constexpr std::chrono::milliseconds kKeepAliveIdle{5000};
constexpr std::chrono::milliseconds kLinger{2};

// httplib's process_request, which reads and answers one request from any Stream, is
// protected: this is the whole of what we need beyond its public API.
class HttpServer : public httplib::Server {
public:
    using httplib::Server::process_request;
};

std::optional<std::uint64_t> contentLengthOf(const httplib::Request& req) {
    if (req.has_header("Transfer-Encoding") || !req.has_header("Content-Length")) return std::nullopt;
    const std::string text = req.get_header_value("Content-Length");
    std::uint64_t value = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
    return value;
}

// JSON text that never throws on bytes that are not UTF-8 (messages may quote user input).
std::string dumpJson(const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void sendError(httplib::Response& res, int status, const std::string& code,
               const std::string& message) {
    res.status = status;
    res.set_content(dumpJson(errorDocument(code, message)) + "\n", "application/json");
}

int statusOf(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::BadParameter: return 400;
        case ErrorKind::TooLarge: return 413;
        case ErrorKind::Undecodable: return 415;
        case ErrorKind::Unusable: return 422;
        case ErrorKind::Internal: return 500;
    }
    return 500;
}

int statusOf(ServiceErrorKind kind) {
    switch (kind) {
        case ServiceErrorKind::BadRequest: return 400;
        case ServiceErrorKind::NotFound: return 404;
        case ServiceErrorKind::Overloaded: return 429;
        case ServiceErrorKind::Unavailable: return 503;
        case ServiceErrorKind::Deadline: return 504;
    }
    return 500;
}

// Runs a handler body, turning every failure into the contract's JSON error.
template <class F>
void guarded(httplib::Response& res, F&& body) {
    try {
        body();
    } catch (const Error& e) {
        sendError(res, statusOf(e.kind()), e.code(), e.what());
    } catch (const ServiceError& e) {
        if (e.kind() == ServiceErrorKind::Overloaded) res.set_header("Retry-After", "1");
        sendError(res, statusOf(e.kind()), e.code(), e.what());
    } catch (const std::exception& e) {
        sendError(res, 500, "internal_error", e.what());
    }
}

KeyValues queryOf(const httplib::Request& req) {
    KeyValues kv;
    for (const auto& [k, v] : req.params) kv.emplace_back(k, v);
    return kv;
}

// If-None-Match (weak comparison, as RFC 9110 asks for this header).
bool etagMatches(const std::string& header, const std::string& etag) {
    std::size_t pos = 0;
    while (pos < header.size()) {
        std::size_t end = header.find(',', pos);
        if (end == std::string::npos) end = header.size();
        std::string tag = header.substr(pos, end - pos);
        tag.erase(0, tag.find_first_not_of(" \t"));
        tag.erase(tag.find_last_not_of(" \t") + 1);
        if (tag.rfind("W/", 0) == 0) tag.erase(0, 2);
        if (tag == "*" || tag == etag) return true;
        pos = end + 1;
    }
    return false;
}

void sendReply(const httplib::Request& req, httplib::Response& res, const ProbeReply& reply,
               int status) {
    res.set_header("ETag", reply.etag);
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Probe-Id", reply.id);
    res.set_header("X-Probe-Cache", std::string(sourceName(reply.source)));
    if ((req.method == "GET" || req.method == "HEAD") && req.has_header("If-None-Match") &&
        etagMatches(req.get_header_value("If-None-Match"), reply.etag)) {
        res.status = 304;
        return;
    }
    res.status = status;
    res.set_content(*reply.body, reply.contentType);
}

std::string isoNow() {
    auto now = std::chrono::system_clock::now();
    std::time_t t = std::chrono::system_clock::to_time_t(now);
    auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[80];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms.count()));
    return buf;
}

// One line per event on stderr, written with a single call so lines never interleave.
void logLine(nlohmann::json line) {
    line["ts"] = isoNow();
    std::string text = dumpJson(line) + "\n";
    std::fwrite(text.data(), 1, text.size(), stderr);
}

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

// Equal strings, in a time that does not depend on where they differ (both are hashed first,
// so neither the length nor a prefix of the secret leaks through timing).
bool constantTimeEquals(std::string_view a, std::string_view b) {
    const std::string ha = sha256Hex(a), hb = sha256Hex(b);
    unsigned diff = 0;
    for (std::size_t i = 0; i < ha.size(); ++i)
        diff |= static_cast<unsigned>(static_cast<unsigned char>(ha[i]) ^
                                      static_cast<unsigned char>(hb[i]));
    return diff == 0;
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

struct Route {
    std::string pattern;
    std::vector<std::string> allow;  // besides OPTIONS
};

const std::vector<Route>& routes() {
    static const std::vector<Route> all = {
        {"/v1/probes", {"POST"}},
        {R"(/v1/probes/[^/]+/preview\.png)", {"GET", "HEAD"}},
        {"/v1/probes/[^/]+", {"GET", "HEAD"}},
        {"/healthz", {"GET", "HEAD"}},
        {"/metrics", {"GET", "HEAD"}},
    };
    return all;
}

std::string allowHeader(const std::vector<std::string>& methods) {
    std::string out;
    for (const auto& m : methods) out += m + ", ";
    return out + "OPTIONS";
}

struct Refusal {
    int status;
    const char* reason;  // the status line's phrase
    const char* code;
    const char* message;
    const char* label;   // probe_http_refused_total{reason=...}
};

// The answer to a request whose reading broke a limit (RequestLimiter).
Refusal refusalOf(ReadRefusal refusal) {
    switch (refusal) {
        case ReadRefusal::RequestLineTooLong:
            return {414, "URI Too Long", "uri_too_long", "the request line is longer than 8 KiB",
                    "request_line_too_long"};
        case ReadRefusal::HeaderTooLarge:
            return {431, "Request Header Fields Too Large", "request_header_fields_too_large",
                    "a header line is longer than 8 KiB, or all of them longer than "
                    "--max-header-kb",
                    "header_too_large"};
        case ReadRefusal::Timeout:
            return {408, "Request Timeout", "request_timeout",
                    "the request did not arrive in time (--header-timeout-s for the headers, "
                    "--min-upload-rate-kb for the body)",
                    "timeout"};
        case ReadRefusal::None: break;
    }
    return {400, "Bad Request", "bad_request", "malformed request", "none"};
}

}  // namespace

// Everything one running server owns; handlers capture it by reference.
class App {
public:
    App(const ServerOptions& options, PreviewRenderer* renderer)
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
        configure();
        addRoutes();
    }

    int run();
    // Reads and answers one request on the calling thread; false when the connection must
    // close.
    bool serveOne(Connection& connection);
    // A worker's turn with a connection: its requests while they come back to back and no
    // other connection waits for a worker, then back to the idle ones (or closed).
    void serveSocket(std::unique_ptr<SocketConnection> connection, IdleConnections& idle,
                     const std::atomic<unsigned>& othersWaiting);
    RequestLimits limits() const;

private:
    void configure();
    void addRoutes();
    // The answer to a refused read, counted in probe_http_refused_total.
    Refusal countRefusal(ReadRefusal refusal);
    std::string refusalResponse(ReadRefusal refusal);
    void upload(const httplib::Request& req, httplib::Response& res);
    void healthz(httplib::Response& res);
    void metrics(httplib::Response& res);
    void serveStatic(const httplib::Request& req, httplib::Response& res);
    void logRequest(const httplib::Request& req, const httplib::Response& res);

    const ServerOptions& options_;
    Metrics metrics_;
    Cache cache_;
    ProbeService service_;
    StaticFiles statics_;
    HttpServer svr_;
};

RequestLimits App::limits() const {
    RequestLimits l;
    l.maxHeaderBytes = std::uint64_t(options_.maxHeaderKb) << 10;
    l.headerTimeout = std::chrono::seconds(options_.headerTimeoutS);
    l.minBodyBytesPerSecond = std::uint64_t(options_.minUploadRateKb) << 10;
    l.maxBodyBytes = options_.maxUploadMb << 20;
    return l;
}

Refusal App::countRefusal(ReadRefusal refusal) {
    const Refusal r = refusalOf(refusal);
    metrics_.inc("probe_http_refused_total", {{"reason", r.label}});
    return r;
}

std::string App::refusalResponse(ReadRefusal refusal) {
    const Refusal r = countRefusal(refusal);
    const std::string body = dumpJson(errorDocument(r.code, r.message)) + "\n";
    return "HTTP/1.1 " + std::to_string(r.status) + " " + r.reason +
           "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
           "\r\nConnection: close\r\n\r\n" + body;
}

bool App::serveOne(Connection& connection) {
    tlsConnection = &connection;
    const bool more = serveRequest(
        connection, kKeepAliveRequests,
        [&](bool last) {
            bool closed = false;
            const bool written = svr_.process_request(connection, last, closed, nullptr);
            return written && !closed;
        },
        [&](ReadRefusal refusal) { return refusalResponse(refusal); });
    tlsConnection = nullptr;
    return more;
}

void App::serveSocket(std::unique_ptr<SocketConnection> connection, IdleConnections& idle,
                      const std::atomic<unsigned>& othersWaiting) {
    for (;;) {
        switch (connection->waitForRequest(kLinger)) {
            case Connection::Next::Closed: return;
            case Connection::Next::Silent: idle.park(std::move(connection)); return;
            case Connection::Next::Request: break;
        }
        if (!serveOne(*connection)) return;
        // Others queue for a worker: this one goes behind them (at once, if it has sent more).
        if (othersWaiting > 0) {
            idle.park(std::move(connection));
            return;
        }
    }
}

void App::configure() {
    // Sockets, threads, timeouts and keep-alive are ours (listener.h, connection.h); httplib
    // parses and routes.
    svr_.set_payload_max_length(options_.maxUploadMb << 20);
    svr_.set_keep_alive_max_count(kKeepAliveRequests);  // the Keep-Alive header's numbers
    svr_.set_keep_alive_timeout(kKeepAliveIdle.count() / 1000);
    // CORS: '*' for every origin (the default), or the request's Origin echoed when it is in
    // the --cors-origins allow-list (nothing for other origins, so browsers refuse them).
    const std::vector<std::string> origins = splitList(options_.corsOrigins);
    const bool anyOrigin = std::find(origins.begin(), origins.end(), "*") != origins.end();
    httplib::Headers defaults = {
        {"Access-Control-Expose-Headers", "ETag, Location, Retry-After, X-Probe-Id, X-Probe-Cache"},
    };
    if (anyOrigin) defaults.emplace("Access-Control-Allow-Origin", "*");
    svr_.set_default_headers(defaults);
    svr_.set_pre_routing_handler([origins, anyOrigin](const httplib::Request& req,
                                                      httplib::Response& res) {
        tlsRequestStart = Clock::now();
        if (tlsConnection) tlsConnection->limiter().headersDone(tlsRequestStart, contentLengthOf(req));
        if (!anyOrigin) {
            res.set_header("Vary", "Origin");
            const std::string origin = req.get_header_value("Origin");
            if (!origin.empty() && std::find(origins.begin(), origins.end(), origin) != origins.end())
                res.set_header("Access-Control-Allow-Origin", origin);
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    // Responses httplib makes itself (413 over --max-upload-mb, 400 bad request line, 404
    // unrouted) get the same JSON body as ours.
    svr_.set_error_handler(httplib::Server::HandlerWithResponse(
        [this](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        // A read our limiter refused: httplib saw a failed read and says 400.
        if (const ReadRefusal refusal =
                tlsConnection ? tlsConnection->limiter().refusal() : ReadRefusal::None;
            refusal != ReadRefusal::None) {
            const Refusal r = countRefusal(refusal);
            sendError(res, r.status, r.code, r.message);
            return httplib::Server::HandlerResponse::Handled;
        }
        switch (res.status) {
            case 400: sendError(res, 400, "bad_request", "malformed request"); break;
            case 404: sendError(res, 404, "not_found", "no such resource"); break;
            case 405: sendError(res, 405, "method_not_allowed", "method not allowed"); break;
            case 413:
                sendError(res, 413, "payload_too_large",
                          "the request body is larger than the server accepts");
                break;
            case 414: sendError(res, 414, "uri_too_long", "the request target is too long"); break;
            default: sendError(res, res.status, "error", "request failed");
        }
        return httplib::Server::HandlerResponse::Handled;
    }));
    svr_.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "unexpected failure";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            sendError(res, 500, "internal_error", what);
        });
    svr_.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
        logRequest(req, res);
    });
}

void App::addRoutes() {
    using httplib::Request;
    using httplib::Response;
    svr_.Post("/v1/probes", [this](const Request& req, Response& res) { upload(req, res); });
    svr_.Get(R"(/v1/probes/([^/]+)/preview\.png)", [this](const Request& req, Response& res) {
        guarded(res, [&] {
            sendReply(req, res, service_.preview(req.matches[1].str(), queryOf(req)), 200);
        });
    });
    svr_.Get("/v1/probes/([^/]+)", [this](const Request& req, Response& res) {
        guarded(res,
                [&] { sendReply(req, res, service_.get(req.matches[1].str(), queryOf(req)), 200); });
    });
    svr_.Get("/healthz", [this](const Request&, Response& res) { healthz(res); });
    svr_.Get("/metrics", [this](const Request&, Response& res) { metrics(res); });

    // Wrong methods on known routes: 405 with Allow.
    for (const Route& route : routes()) {
        auto notAllowed = [allow = allowHeader(route.allow)](const Request& req, Response& res) {
            res.set_header("Allow", allow);
            sendError(res, 405, "method_not_allowed",
                      req.method + " is not allowed here; use " + allow);
        };
        auto has = [&](const char* m) {
            return std::find(route.allow.begin(), route.allow.end(), m) != route.allow.end();
        };
        if (!has("GET")) svr_.Get(route.pattern, notAllowed);
        if (!has("POST")) svr_.Post(route.pattern, notAllowed);
        svr_.Put(route.pattern, notAllowed);
        svr_.Patch(route.pattern, notAllowed);
        svr_.Delete(route.pattern, notAllowed);
    }
    // CORS preflight on every path.
    svr_.Options(".*", [](const Request& req, Response& res) {
        std::string allow = "GET, HEAD, OPTIONS";
        for (const Route& route : routes())
            if (std::regex_match(req.path, std::regex(route.pattern)))
                allow = allowHeader(route.allow);
        res.status = 204;
        res.set_header("Allow", allow);
        res.set_header("Access-Control-Allow-Methods", allow);
        res.set_header("Access-Control-Allow-Headers",
                       "Content-Type, If-None-Match, Authorization");
        res.set_header("Access-Control-Max-Age", "86400");
    });

    // Everything else: the web page and its files, GET only.
    svr_.Get("/.*", [this](const Request& req, Response& res) { serveStatic(req, res); });
    auto otherMethods = [this](const Request& req, Response& res) {
        if (statics_.resolve(req.path)) {
            res.set_header("Allow", "GET, HEAD, OPTIONS");
            sendError(res, 405, "method_not_allowed", req.method + " is not allowed here");
        } else {
            sendError(res, 404, "not_found", "no such resource: " + req.path);
        }
    };
    svr_.Post("/.*", otherMethods);
    svr_.Put("/.*", otherMethods);
    svr_.Patch("/.*", otherMethods);
    svr_.Delete("/.*", otherMethods);
}

void App::upload(const httplib::Request& req, httplib::Response& res) {
    guarded(res, [&] {
        if (!options_.apiToken.empty()) {
            const std::string auth = req.get_header_value("Authorization");
            const std::string_view prefix = "Bearer ";
            const bool ok = auth.size() > prefix.size() && auth.compare(0, prefix.size(), prefix) == 0 &&
                            constantTimeEquals(std::string_view(auth).substr(prefix.size()),
                                               options_.apiToken);
            if (!ok) {
                res.set_header("WWW-Authenticate", "Bearer");
                sendError(res, 401, "unauthorized",
                          "uploads need the header 'Authorization: Bearer <token>' with this "
                          "server's --api-token");
                return;
            }
        }
        // httplib checks Content-Length; a chunked body is checked here.
        if (req.body.size() > (options_.maxUploadMb << 20))
            throw Error(ErrorKind::TooLarge, "payload_too_large",
                        "the request body is larger than " + std::to_string(options_.maxUploadMb) +
                            " MiB");
        std::vector<std::string_view> parts;
        if (req.is_multipart_form_data()) {
            static const char* kFaces[] = {"px", "nx", "py", "ny", "pz", "nz"};
            if (auto it = req.files.find("probe"); it != req.files.end()) {
                parts.push_back(it->second.content);
            } else {
                std::string missing;
                for (const char* face : kFaces) {
                    auto f = req.files.find(face);
                    if (f == req.files.end())
                        missing += std::string(missing.empty() ? "" : " ") + face;
                    else
                        parts.push_back(f->second.content);
                }
                if (!missing.empty())
                    throw ServiceError(
                        ServiceErrorKind::BadRequest, "missing_field",
                        "multipart uploads carry a field 'probe', or six fields px nx py ny pz "
                        "nz; missing: " + missing);
            }
        } else {
            const std::string type = req.get_header_value("Content-Type");
            const std::string base = type.substr(0, type.find(';'));
            if (!base.empty() && base != "application/octet-stream" &&
                base.rfind("image/", 0) != 0)
                throw Error(ErrorKind::Undecodable, "unsupported_media_type",
                            "send the image as application/octet-stream, an image/* type, or "
                            "multipart/form-data; got " + base);
            parts.push_back(req.body);
        }
        ProbeReply reply = service_.upload(parts, queryOf(req));
        if (reply.created) res.set_header("Location", "/v1/probes/" + reply.id);
        sendReply(req, res, reply, reply.created ? 201 : 200);
    });
}

void App::healthz(httplib::Response& res) {
    // An enabled disk cache that cannot be written: answers still come (computed, or from
    // memory), but new results are not durable. "degraded" until a write works again. For the
    // disk store "writable" covers real writes: a failed put (ENOSPC, EFBIG, ...) counts until
    // a write as large works (DiskStore::writable); stats after it, which may clear that.
    const bool writable = cache_.writable();
    const CacheStats s = cache_.stats();
    const bool degraded = options_.diskCacheMb > 0 && !writable;
    nlohmann::json j = {
        {"status", degraded ? "degraded" : "ok"},
        {"cache",
         {{"dir", cache_.dir().string()},
          {"writable", writable},
          {"memory_bytes", s.memoryBytes},
          {"memory_entries", s.memoryEntries},
          {"disk_bytes", s.disk.bytes},
          {"disk_entries", s.disk.entries}}},
        {"renderer", service_.rendererStatus()},
        {"web", {{"root", statics_.root().string()}, {"page", statics_.hasPage()}}},
        {"queue",
         {{"pending", service_.pendingComputations()},
          {"running", service_.runningComputations()},
          {"limit", options_.queue}}},
        {"pixels",
         {{"bytes_in_use", service_.pixelBudget().used()},
          {"peak_bytes", service_.pixelBudget().peak()},
          {"budget_bytes", service_.pixelBudget().limit()}}},
    };
    j["cache"]["backend"] = std::string(cache_.store().backend());
    if (!cache_.remote()) {
        j["cache"]["last_write_error"] = s.disk.lastWriteError;  // "" when writes work
        j["cache"]["write_failures"] = s.disk.writeFailures;
    }
    if (cache_.remote()) {
        // A shared store (Redis) that does not answer: answers still come (from memory, or
        // computed here), but replicas no longer share them. "degraded" until it answers.
        const bool reachable = cache_.reachable();
        j["cache"]["location"] = cache_.store().location();
        j["cache"]["reachable"] = reachable;
        j["cache"]["writable"] = cache_.writable();
        j["cache"]["errors"] = s.disk.errors;
        j["cache"]["last_error"] = s.disk.lastWriteError;  // e.g. "connect: Connection refused"
        j["status"] = reachable ? "ok" : "degraded";
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(dumpJson(j) + "\n", "application/json");
}

void App::metrics(httplib::Response& res) {
    const CacheStats s = cache_.stats();
    auto d = [](std::uint64_t v) { return static_cast<double>(v); };
    // The store tier is labelled by its backend: tier="disk" (output unchanged for the default
    // disk cache) or tier="redis", whose hits are the lookups Redis answered.
    const std::string store(cache_.store().backend());
    std::vector<Sample> samples = {
        {"probe_cache_hits_total", MetricType::Counter, "Cache lookups answered, by tier.",
         {{"tier", "memory"}}, d(s.memoryHits)},
        {"probe_cache_hits_total", MetricType::Counter, "", {{"tier", store}}, d(s.diskHits)},
        {"probe_cache_misses_total", MetricType::Counter, "Cache lookups found in neither tier.",
         {}, d(s.misses)},
        {"probe_cache_bytes", MetricType::Gauge, "Bytes held by each cache tier.",
         {{"tier", "memory"}}, d(s.memoryBytes)},
        {"probe_cache_bytes", MetricType::Gauge, "", {{"tier", store}}, d(s.disk.bytes)},
        {"probe_cache_entries", MetricType::Gauge, "Entries held by each cache tier.",
         {{"tier", "memory"}}, d(s.memoryEntries)},
        {"probe_cache_entries", MetricType::Gauge, "", {{"tier", store}}, d(s.disk.entries)},
        {"probe_cache_evictions_total", MetricType::Counter, "Entries evicted to fit the bound.",
         {{"tier", "memory"}}, d(s.memoryEvictions)},
        {"probe_cache_evictions_total", MetricType::Counter, "", {{"tier", store}},
         d(s.disk.evictions)},
        {"probe_cache_corrupt_total", MetricType::Counter,
         "Disk entries found damaged (checksum, length) and dropped.", {}, d(s.disk.corrupt)},
        {"probe_cache_write_failures_total", MetricType::Counter, "Disk writes that failed.", {},
         d(s.disk.writeFailures)},
        {"probe_cache_store_up", MetricType::Gauge,
         "1 when the cache's store tier (disk, or a shared Redis) answered its last round trip.",
         {{"backend", std::string(cache_.store().backend())}}, cache_.writable() ? 1.0 : 0.0},
        {"probe_cache_store_errors_total", MetricType::Counter,
         "Failed round trips to a remote store (unreachable, timeouts, error replies).", {},
         d(s.disk.errors)},
        {"probe_queue_pending", MetricType::Gauge, "Computations running or waiting.", {},
         d(service_.pendingComputations())},
        {"probe_queue_running", MetricType::Gauge, "Computations running.", {},
         d(service_.runningComputations())},
    };
    if (cache_.remote()) {
        // A remote store's bytes, entries and evictions are not known here, and a false 0 is
        // worse than no series, so those are omitted. DBSIZE and INFO's used_memory and
        // evicted_keys cover the whole database or server (other prefixes, other tenants),
        // counting our prefix means a SCAN of the keyspace (O(keys), and a scrape that waits
        // on a Redis that is down), and TTL expiry is Redis's own. Only hits are ours.
        std::erase_if(samples, [&](const Sample& x) {
            return x.name != "probe_cache_hits_total" && x.labels == Labels{{"tier", store}};
        });
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(metrics_.render(samples), "text/plain; version=0.0.4; charset=utf-8");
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
        sendError(res, 500, "internal_error", "cannot read a static file");
        return;
    }
    const std::string etag = quotedEtag(body);
    res.set_header("ETag", etag);
    res.set_header("Cache-Control", "no-cache");
    if (req.has_header("If-None-Match") && etagMatches(req.get_header_value("If-None-Match"), etag)) {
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
    if (auto q = req.target.find('?'); q != std::string::npos) line["query"] = req.target.substr(q + 1);
    if (res.has_header("X-Probe-Cache")) line["cache"] = res.get_header_value("X-Probe-Cache");
    if (res.has_header("X-Probe-Id")) line["id"] = res.get_header_value("X-Probe-Id");
    logLine(std::move(line));
}

int App::run() {
    // SIGINT/SIGTERM are taken by a waiting thread (no handler, no globals).
    const sigset_t stopSignals = stopSignalSet();
    blockStopSignals();

    Listener listener;
    if (const std::string error = listener.open(options_.host, options_.port); !error.empty()) {
        logLine({{"level", "error"},
                 {"msg", "cannot listen"},
                 {"host", options_.host},
                 {"port", options_.port},
                 {"error", error}});
        return 1;
    }
    std::atomic<bool> finished{false};
    std::thread stopper([&] {
        int sig = 0;
        sigwait(&stopSignals, &sig);
        if (finished) return;
        logLine({{"level", "info"}, {"msg", "stopping"}, {"signal", sig}});
        listener.stop();
    });
    const int port = listener.port();
    logLine({{"level", "info"},
             {"msg", "listening"},
             {"url", "http://" + options_.host + ":" + std::to_string(port)},
             {"port", port},
             {"cache_dir", cache_.dir().string()},
             {"cache_writable", cache_.writable()},
             {"web_root", statics_.root().string()},
             {"threads", httpThreads(options_)},
             {"compute_threads", computeThreads(options_)},
             {"queue", options_.queue}});
    {
        // Connections that have sent something queue for a worker; silent ones (just
        // accepted, or between requests) wait in `idle`, holding no worker.
        const RequestLimits requestLimits = limits();
        const auto readTimeout = std::chrono::seconds(options_.readTimeoutS);
        const auto writeTimeout = std::chrono::seconds(options_.writeTimeoutS);
        httplib::ThreadPool workers(httpThreads(options_));
        std::atomic<unsigned> waiting{0};  // readable, no worker yet
        std::function<void(std::unique_ptr<SocketConnection>)> dispatch;
        IdleConnections idle(kKeepAliveIdle, [&](std::unique_ptr<SocketConnection> c) { dispatch(std::move(c)); });
        dispatch = [&](std::unique_ptr<SocketConnection> c) {
            ++waiting;
            workers.enqueue([this, &idle, &waiting, raw = c.release()] {
                --waiting;
                serveSocket(std::unique_ptr<SocketConnection>(raw), idle, waiting);
            });
        };
        listener.run([&](int fd) {
            idle.park(std::make_unique<SocketConnection>(fd, requestLimits, readTimeout, writeTimeout));
        });
        idle.stop();         // closes the silent connections
        workers.shutdown();  // answers the requests already read or queued, then joins
    }
    finished = true;
    pthread_kill(stopper.native_handle(), SIGTERM);  // wakes the waiter if it still waits
    stopper.join();
    logLine({{"level", "info"}, {"msg", "stopped"}});
    return 0;
}

InProcessServer::InProcessServer(const ServerOptions& options)
    : options_(std::make_unique<ServerOptions>(options)),
      app_(std::make_unique<App>(*options_, nullptr)) {}

InProcessServer::~InProcessServer() = default;

std::string InProcessServer::exchange(std::string_view request) {
    MemoryConnection connection(request, app_->limits());
    while (connection.waitForRequest(std::chrono::milliseconds(0)) == Connection::Next::Request &&
           app_->serveOne(connection)) {
    }
    return connection.output();
}

int runServer(const ServerOptions& options, PreviewRenderer* renderer) {
    App app(options, renderer);
    return app.run();
}

}  // namespace probe::server
