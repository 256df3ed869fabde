// probe-server's command-line options: one struct, parsed from argv with the environment as
// fallback (PROBE_PORT, PROBE_CACHE_DIR, ... and PORT), validated in one place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace probe::server {

struct ServerOptions {
    std::string host = "127.0.0.1";
    int port = 8080;                      // 0: any free port (printed on start)
    std::string cacheDir = "var/cache";   // relative to the working directory
    std::string webRoot;                  // folder holding web/ and shaders/; empty: search
    std::uint64_t maxUploadMb = 256;      // request bodies above this answer 413
    std::uint64_t maxPixels = std::uint64_t(16384) * 8192;  // texels per image, else 413
    unsigned threads = 0;                 // HTTP worker threads; 0: from the cores
    unsigned computeThreads = 0;          // concurrent computations; 0: the cores
    unsigned queue = 16;                  // computations running or waiting, else 429
    std::uint64_t cacheMb = 256;          // in-memory LRU, bytes of keys and values
    std::uint64_t diskCacheMb = 4096;     // on-disk store under cacheDir
    std::string cache = "disk";           // store tier: disk, or redis://HOST[:PORT][/DB]
    std::uint64_t cacheTtlS = 7 * 24 * 3600;  // Redis entries: seconds after the last read
    unsigned readTimeoutS = 30;           // most seconds between two reads of a request, else 408
    unsigned writeTimeoutS = 30;          // a client taking no response byte this long is closed
    unsigned drainTimeoutS = 30;          // SIGTERM: requests under way finish within this, else 503
    unsigned maxHeaderKb = 32;            // request line and headers together, else 431
    unsigned headerTimeoutS = 20;         // all headers within this of the first byte, else 408
    unsigned minUploadRateKb = 16;        // the body's grace grows by what arrives at this rate
    std::uint64_t bodyBudgetMb = 512;     // request bodies in memory at once, else 503
    std::size_t maxConnections = 0;       // 0: the descriptor limit less a reserve; past it 503
    unsigned maxConnectionsPerIp = 64;    // per client address; past it 503
    bool trustProxy = false;              // the per-IP cap reads X-Forwarded-For
    unsigned debugComputeDelayMs = 0;     // testing: sleep inside every computation
    unsigned renderThreads = 2;           // preview render threads (one GLES context each)
    std::string renderer = "egl";         // egl | on-demand | none (previews answer 503)
    unsigned debugDiskWriteDelayMs = 0;   // testing: pause halfway through every disk write
    std::string debugDiskFail = "none";   // testing: none|bytes|result|record|folder
    std::string apiToken;                 // non-empty: POST needs Authorization: Bearer <token>
    bool accessLog = true;                // one JSON line per request on stderr
    std::string corsOrigins = "*";        // "*" or a comma-separated allow-list of origins
    std::uint64_t pixelBudgetMb = 0;      // decoded pixels in flight, MiB; 0: unbounded
    unsigned deadlineS = 0;               // per computation; 0: none
};

struct OptionsOutcome {
    ServerOptions options;
    bool help = false;
    std::string error;  // one line; non-empty means exit status 2
};

using GetEnv = std::function<const char*(const char* name)>;

// args excludes argv[0]. Command line wins over PROBE_* variables, which win over PORT.
OptionsOutcome parseOptions(const std::vector<std::string>& args, const GetEnv& getenv);

std::string usage();

// Threads to use once 0 ("from the cores") is resolved.
unsigned httpThreads(const ServerOptions& options);
unsigned computeThreads(const ServerOptions& options);

}  // namespace probe::server
