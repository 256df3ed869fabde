// HTTP requests as a client sends them, through everything the server does with them short of
// the socket: the transport's receive path (RequestReceiver: RFC 9112's request line, field
// and framing rules, where headers end, Content-Length and chunked framing, pipelining, the
// request limits and the body budget), httplib's parser
// (request line, headers, chunked bodies, multipart/form-data) over the received request, our
// routes, the upload handling (the 'probe' field or six faces), decoding and the cache. Any
// input must get well-formed answers (or none for a request the input cuts short), never a
// 500, a crash, a leak or undefined behaviour.
// httplib itself is Debian's prebuilt library, not instrumented: coverage guides through our
// code; its faults show only as crashes or as wrong answers.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "server.h"

namespace {

char cacheDir[] = "/tmp/fuzz-http-XXXXXX";

probe::server::InProcessServer& server() {
    static probe::server::InProcessServer* s = [] {
        probe::server::ServerOptions o;
        if (!mkdtemp(cacheDir)) std::abort();
        std::atexit([] { std::filesystem::remove_all(cacheDir); });
        o.cacheDir = cacheDir;
        o.diskCacheMb = 0;        // memory only: nothing written per input
        o.cacheMb = 4;            // bounded, so the process does not grow
        o.renderer = "none";
        o.maxUploadMb = 1;
        o.maxPixels = 1 << 16;    // small images only: executions stay fast
        o.computeThreads = 1;
        o.accessLog = false;
        return new probe::server::InProcessServer(o);
    }();
    return *s;
}

// The 5xx a request may be answered with: 503 (busy), and the framing refusals 501 (a
// transfer coding other than chunked) and 505 (not HTTP/1.x).
bool allowedServerError(std::string_view status) {
    return status == "503" || status == "501" || status == "505";
}

// Each answer on the connection starts with a status line; none is a 500.
bool wellFormed(std::string_view out) {
    for (std::size_t at = 0; at < out.size();) {
        if (out.substr(at, 9) != "HTTP/1.1 " || out.size() < at + 12) return false;
        if (out.substr(at + 9, 1) == "5" && !allowedServerError(out.substr(at + 9, 3)))
            return false;
        const std::size_t next = out.find("\r\nHTTP/1.1 ", at + 1);
        at = next == std::string_view::npos ? out.size() : next + 2;
    }
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string out =
        server().exchange(std::string_view(reinterpret_cast<const char*>(data), size));
    if (!wellFormed(out)) __builtin_trap();
    return 0;
}
