// probe-server assembled: the transport (listener, event loop), the HTTP application and the
// workers that run it. runServer serves sockets until a stop signal; InProcessServer gives the
// same receive path and routes bytes in memory (the HTTP fuzz target and tests).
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

// Listens until SIGINT or SIGTERM, then drains (EventLoop::shutdown, --drain-timeout-s).
// Returns the process exit status: 0 after a clean drain, 1 when it cannot listen. A drain
// that times out exits the process with status 1 (what was left answered 503), a second
// stop signal with 128 + its number. `renderer` may be null (previews answer 503).
int runServer(const ServerOptions& options, PreviewRenderer* renderer = nullptr);

// The server's receive path (RequestReceiver: framing, limits, body budget), routes and cache
// without sockets (no preview renderer): the bytes a client sends in, the bytes the server
// writes back out, as on one connection (keep-alive requests in `request` are answered in
// turn; a request cut short by the end of the input gets no answer).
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
