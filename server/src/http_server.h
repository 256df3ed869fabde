// The HTTP face of the service (the only file that includes httplib.h): routes, CORS,
// ETags, JSON errors, /healthz, /metrics, static files and the access log.
#pragma once

#include "options.h"

namespace probe::server {

class PreviewRenderer;

// Listens until SIGINT or SIGTERM. Returns the process exit status (0 after a clean stop,
// 1 when it cannot listen). `renderer` may be null (previews answer 503).
int runServer(const ServerOptions& options, PreviewRenderer* renderer = nullptr);

}  // namespace probe::server
