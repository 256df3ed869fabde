// The HTTP face of the service (the only file that includes httplib.h): routes, CORS,
// ETags, JSON errors, /healthz, /metrics, static files and the access log.
#pragma once

#include "options.h"

namespace probe::server {

class PreviewRenderer;

// Blocks SIGINT and SIGTERM in the calling thread and in every thread it starts afterwards,
// so that runServer's waiting thread takes them. Call it before starting any other thread
// (the preview renderer's, say); runServer calls it too.
void blockStopSignals();

// Listens until SIGINT or SIGTERM. Returns the process exit status (0 after a clean stop,
// 1 when it cannot listen). `renderer` may be null (previews answer 503).
int runServer(const ServerOptions& options, PreviewRenderer* renderer = nullptr);

}  // namespace probe::server
