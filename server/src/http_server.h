// The HTTP face of the service (httplib.h is included only by its .cpp and connection.h):
// routes, CORS, ETags, JSON errors, /healthz, /metrics, static files and the access log.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "options.h"

namespace probe::server {

class PreviewRenderer;
class App;

// Blocks SIGINT and SIGTERM in the calling thread and in every thread it starts afterwards,
// so that runServer's waiting thread takes them. Call it before starting any other thread
// (the preview renderer's, say); runServer calls it too.
void blockStopSignals();

// Listens until SIGINT or SIGTERM. Returns the process exit status (0 after a clean stop,
// 1 when it cannot listen). `renderer` may be null (previews answer 503).
int runServer(const ServerOptions& options, PreviewRenderer* renderer = nullptr);

// The server's routes, limits and cache without sockets (no preview renderer): the bytes a
// client sends in, the bytes the server writes back out, as on one connection (keep-alive
// requests in `request` are answered in turn). For the HTTP fuzz target and tests.
class InProcessServer {
public:
    explicit InProcessServer(const ServerOptions& options);
    ~InProcessServer();
    InProcessServer(const InProcessServer&) = delete;
    InProcessServer& operator=(const InProcessServer&) = delete;

    std::string exchange(std::string_view request);

private:
    std::unique_ptr<ServerOptions> options_;
    std::unique_ptr<App> app_;
};

}  // namespace probe::server
