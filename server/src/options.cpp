#include "options.h"

#include <algorithm>
#include <charconv>
#include <limits>
#include <sstream>
#include <thread>

#include "storage/redis_store.h"

namespace probe::server {
namespace {

// Parses a whole decimal string into [lo, hi]; false on anything else.
template <class T>
bool parseNumber(const std::string& text, T lo, T hi, T& out) {
    T value{};
    const char* end = text.data() + text.size();
    auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (ec != std::errc() || ptr != end || text.empty() || value < lo || value > hi) return false;
    out = value;
    return true;
}

struct OptionSpec {
    const char* name;   // without the leading "--"
    const char* env;    // PROBE_... variable
    const char* value;  // placeholder in --help
    const char* help;
    // Stores the value; returns an error message ("" when fine).
    std::function<std::string(ServerOptions&, const std::string&)> set;
};

template <class T>
std::function<std::string(ServerOptions&, const std::string&)> number(T ServerOptions::*field,
                                                                      T lo, T hi) {
    return [field, lo, hi](ServerOptions& o, const std::string& v) -> std::string {
        if (parseNumber(v, lo, hi, o.*field)) return "";
        return "expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
               "], got '" + v + "'";
    };
}

std::function<std::string(ServerOptions&, const std::string&)> text(
    std::string ServerOptions::*field) {
    return [field](ServerOptions& o, const std::string& v) -> std::string {
        if (v.empty()) return "expects a non-empty value";
        o.*field = v;
        return "";
    };
}

const std::vector<OptionSpec>& specs() {
    constexpr auto kU32 = std::numeric_limits<unsigned>::max();
    constexpr std::uint64_t kMb = std::uint64_t(1) << 20;  // keeps MiB * 2^20 in 64 bits
    static const std::vector<OptionSpec> all = {
        {"host", "PROBE_HOST", "H", "address to listen on (default 127.0.0.1)",
         text(&ServerOptions::host)},
        {"port", "PROBE_PORT", "P", "TCP port, 0 for any free one (default 8080; also PORT)",
         number(&ServerOptions::port, 0, 65535)},
        {"cache-dir", "PROBE_CACHE_DIR", "DIR",
         "on-disk cache, relative to the working directory (default var/cache)",
         text(&ServerOptions::cacheDir)},
        {"web-root", "PROBE_WEB_ROOT", "DIR",
         "folder holding web/ and shaders/ served at / (default: the source tree, or beside "
         "the binary)",
         text(&ServerOptions::webRoot)},
        {"max-upload-mb", "PROBE_MAX_UPLOAD_MB", "N",
         "largest request body in MiB; larger ones answer 413 (default 256)",
         number(&ServerOptions::maxUploadMb, std::uint64_t(1), kMb)},
        {"max-pixels", "PROBE_MAX_PIXELS", "N",
         "most texels per image, checked from the header; more answer 413 (default 134217728)",
         number(&ServerOptions::maxPixels, std::uint64_t(1),
                std::numeric_limits<std::uint64_t>::max())},
        {"threads", "PROBE_THREADS", "N", "HTTP worker threads (default 4 per core, at least 16)",
         number(&ServerOptions::threads, 1u, 1024u)},
        {"compute-threads", "PROBE_COMPUTE_THREADS", "N",
         "computations run at once (default: the number of cores)",
         number(&ServerOptions::computeThreads, 1u, 1024u)},
        {"queue", "PROBE_QUEUE", "N",
         "computations running or waiting; more answer 429 with Retry-After (default 16)",
         number(&ServerOptions::queue, 1u, kU32)},
        {"cache-mb", "PROBE_CACHE_MB", "N", "in-memory LRU cache size in MiB, 0 to disable "
         "(default 256)",
         number(&ServerOptions::cacheMb, std::uint64_t(0), kMb)},
        {"disk-cache-mb", "PROBE_DISK_CACHE_MB", "N",
         "on-disk cache size in MiB, oldest access evicted first, 0 to disable (default 4096)",
         number(&ServerOptions::diskCacheMb, std::uint64_t(0), kMb)},
        {"cache", "PROBE_CACHE", "disk|URL",
         "where results, uploads and previews are kept behind the memory LRU: disk (under "
         "--cache-dir), or redis://HOST[:PORT][/DB] shared by replicas (default disk)",
         [](ServerOptions& o, const std::string& v) -> std::string {
             std::string error;
             if (v != "disk" && !parseRedisUrl(v, &error))
                 return v.rfind("redis://", 0) == 0
                            ? error
                            : "expects disk or redis://HOST[:PORT][/DB], got '" + v + "'";
             o.cache = v;
             return "";
         }},
        {"cache-ttl-s", "PROBE_CACHE_TTL_S", "S",
         "lifetime of a Redis entry after its last read in seconds, 0 for none (default "
         "604800, 7 days)",
         number(&ServerOptions::cacheTtlS, std::uint64_t(0), std::uint64_t(10) * 365 * 86400)},
        {"read-timeout", "PROBE_READ_TIMEOUT", "S",
         "most seconds between two reads while a request arrives, else 408 (default 30)",
         number(&ServerOptions::readTimeoutS, 1u, 3600u)},
        {"write-timeout", "PROBE_WRITE_TIMEOUT", "S",
         "a client that takes no byte of its response for this many seconds is closed "
         "(default 30)",
         number(&ServerOptions::writeTimeoutS, 1u, 3600u)},
        {"drain-timeout-s", "PROBE_DRAIN_TIMEOUT_S", "S",
         "on SIGTERM or SIGINT: the listener closes at once and requests under way get this "
         "many seconds to finish, then 503; a second signal exits at once (default 30)",
         number(&ServerOptions::drainTimeoutS, 0u, 3600u)},
        {"max-header-kb", "PROBE_MAX_HEADER_KB", "N",
         "request line and headers together in KiB; more answer 431 (one line: 8 KiB, the "
         "request line 414) (default 32)",
         number(&ServerOptions::maxHeaderKb, 1u, 1024u)},
        {"header-timeout-s", "PROBE_HEADER_TIMEOUT_S", "S",
         "the whole request line and headers must arrive within this, else 408 (default 20)",
         number(&ServerOptions::headerTimeoutS, 1u, 3600u)},
        {"min-upload-rate-kb", "PROBE_MIN_UPLOAD_RATE_KB", "N",
         "a body gets a grace of --header-timeout-s from the end of the headers, extended by "
         "the bytes that arrive at this many KiB/s; past it 408: cuts off clients that "
         "trickle (default 16)",
         number(&ServerOptions::minUploadRateKb, 1u, 1u << 20)},
        {"body-budget-mb", "PROBE_BODY_BUDGET_MB", "N",
         "request bodies held in memory at once (received, not yet answered) in MiB; a body "
         "that does not fit answers 503 with Retry-After; one body alone may pass it, up to "
         "--max-upload-mb; 0 for no bound (default 512)",
         number(&ServerOptions::bodyBudgetMb, std::uint64_t(0), kMb)},
        {"max-connections", "PROBE_MAX_CONNECTIONS", "N",
         "client connections held at once; more answer 503 and are closed (default: the "
         "descriptor limit, raised to its hard value, less 64)",
         number(&ServerOptions::maxConnections, std::size_t(1), std::size_t(1) << 24)},
        {"max-connections-per-ip", "PROBE_MAX_CONNECTIONS_PER_IP", "N",
         "connections held at once per client address; more answer 503 and are closed "
         "(default 64)",
         number(&ServerOptions::maxConnectionsPerIp, 1u, 1u << 24)},
        {"trust-proxy", "PROBE_TRUST_PROXY", "on|off",
         "behind a reverse proxy: the per-IP cap counts the address X-Forwarded-For ends with "
         "(the one the proxy appended), not the proxy's (default off)",
         [](ServerOptions& o, const std::string& v) -> std::string {
             if (v != "on" && v != "off") return "expects on or off, got '" + v + "'";
             o.trustProxy = v == "on";
             return "";
         }},
        {"render-threads", "PROBE_RENDER_THREADS", "N",
         "preview render threads, one EGL context each (default 2)",
         number(&ServerOptions::renderThreads, 1u, 64u)},
        {"renderer", "PROBE_RENDERER", "egl|on-demand|none",
         "preview renderer: egl (headless EGL, device platform first, started in the "
         "background once the server listens), on-demand (the same, started by the first "
         "preview: no Mesa in memory until then), or none (previews answer 503) (default egl)",
         [](ServerOptions& o, const std::string& v) -> std::string {
             if (v != "egl" && v != "on-demand" && v != "none")
                 return "expects egl, on-demand or none, got '" + v + "'";
             o.renderer = v;
             return "";
         }},
        {"debug-compute-delay-ms", "PROBE_DEBUG_COMPUTE_DELAY_MS", "MS",
         "testing only: sleep this long inside every computation (default 0)",
         number(&ServerOptions::debugComputeDelayMs, 0u, 600000u)},
        {"debug-disk-write-delay-ms", "PROBE_DEBUG_DISK_WRITE_DELAY_MS", "MS",
         "testing only: pause this long halfway through every cache file write (default 0)",
         number(&ServerOptions::debugDiskWriteDelayMs, 0u, 600000u)},
        {"debug-disk-fail", "PROBE_DEBUG_DISK_FAIL", "WHAT",
         "testing only: fail every cache write of an upload's image (bytes: ENOSPC), result "
         "(result), record (record), or every folder fsync (folder: EIO), and the health check's "
         "write (default none)",
         [](ServerOptions& o, const std::string& v) -> std::string {
             if (v != "none" && v != "bytes" && v != "result" && v != "record" && v != "folder")
                 return "expects none, bytes, result, record or folder, got '" + v + "'";
             o.debugDiskFail = v;
             return "";
         }},
        {"api-token", "PROBE_API_TOKEN", "T",
         "POST /v1/probes needs 'Authorization: Bearer T' (else 401); GETs stay open "
         "(default: none, uploads open)",
         text(&ServerOptions::apiToken)},
        {"pixel-budget-mb", "PROBE_PIXEL_BUDGET_MB", "N",
         "decoded pixels (float RGB, from the headers) of all computations at once in MiB, "
         "previews included (their decoded probe and readback/PNG buffers); more wait in the "
         "queue; 0 for no bound (default 0)",
         number(&ServerOptions::pixelBudgetMb, std::uint64_t(0), kMb)},
        {"deadline-s", "PROBE_DEADLINE_S", "S",
         "a computation or preview render (queue and pixel-budget wait included) past this "
         "answers 504 and is not cached; 0 for none (default 0)",
         number(&ServerOptions::deadlineS, 0u, 3600u)},
        {"access-log", "PROBE_ACCESS_LOG", "on|off",
         "one JSON line per request on stderr; off keeps only start, stop and errors "
         "(default on)",
         [](ServerOptions& o, const std::string& v) -> std::string {
             if (v != "on" && v != "off") return "expects on or off, got '" + v + "'";
             o.accessLog = v == "on";
             return "";
         }},
        {"cors-origins", "PROBE_CORS_ORIGINS", "LIST",
         "origins allowed by CORS, comma-separated (e.g. https://a.example,https://b.example), "
         "or * for any (default *)",
         text(&ServerOptions::corsOrigins)},
    };
    return all;
}

const OptionSpec* findSpec(const std::string& name) {
    for (const auto& s : specs())
        if (name == s.name) return &s;
    return nullptr;
}

}  // namespace

OptionsOutcome parseOptions(const std::vector<std::string>& args, const GetEnv& getenv) {
    OptionsOutcome out;
    auto apply = [&](const OptionSpec& spec, const std::string& value, const std::string& from) {
        std::string err = spec.set(out.options, value);
        if (!err.empty() && out.error.empty()) out.error = from + " " + err;
    };
    // Environment first (PORT below PROBE_PORT), then the command line over it.
    if (const char* port = getenv("PORT"); port && *port) apply(*findSpec("port"), port, "PORT");
    for (const auto& spec : specs())
        if (const char* v = getenv(spec.env); v && *v) apply(spec, v, spec.env);

    for (std::size_t i = 0; i < args.size() && out.error.empty(); ++i) {
        const std::string& arg = args[i];
        if (arg == "--help" || arg == "-h") {
            out.help = true;
            continue;
        }
        if (arg.rfind("--", 0) != 0) {
            out.error = "unexpected argument '" + arg + "' (see --help)";
            break;
        }
        std::string name = arg.substr(2), value;
        bool inlineValue = false;
        if (auto eq = name.find('='); eq != std::string::npos) {
            value = name.substr(eq + 1);
            name = name.substr(0, eq);
            inlineValue = true;
        }
        const OptionSpec* spec = findSpec(name);
        if (!spec) {
            out.error = "unknown option --" + name + " (see --help)";
            break;
        }
        if (!inlineValue) {
            if (i + 1 >= args.size()) {
                out.error = "option --" + name + " needs a value";
                break;
            }
            value = args[++i];
        }
        apply(*spec, value, "option --" + name);
    }
    return out;
}

std::string usage() {
    std::ostringstream s;
    s << "Usage: probe-server [OPTION]...\n"
         "Serves light-probe irradiance (SH coefficients, 4x4 matrices) over HTTP:\n"
         "POST /v1/probes, GET /v1/probes/{id}, /healthz, /metrics, / (the web page).\n\n"
         "Options (each also read from the environment variable shown):\n";
    for (const auto& spec : specs()) {
        std::string left = std::string("  --") + spec.name + " " + spec.value;
        s << left << std::string(left.size() < 32 ? 32 - left.size() : 1, ' ') << spec.help
          << " [" << spec.env << "]\n";
    }
    s << "  --help                        this text\n"
         "Exit status: 0 after a clean shutdown (SIGINT/SIGTERM), 1 when it cannot listen,\n"
         "2 on a usage error.\n";
    return s.str();
}

unsigned httpThreads(const ServerOptions& options) {
    if (options.threads) return options.threads;
    return std::max(16u, 4 * std::max(1u, std::thread::hardware_concurrency()));
}

unsigned computeThreads(const ServerOptions& options) {
    if (options.computeThreads) return options.computeThreads;
    return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace probe::server
