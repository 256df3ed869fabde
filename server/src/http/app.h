// The HTTP application: the routes of route_table.h over the probe service, with CORS,
// ETags, JSON errors, static files, /healthz, /metrics, /openapi.json and the access log.
// It answers requests that the transport has received whole (serve), and the requests the
// transport refused (refusalAnswer); it never touches a socket.
#pragma once

#include <functional>
#include <string>

#include "http/httplib_bridge.h"
#include "http/static_files.h"
#include "options.h"
#include "service/metrics.h"
#include "service/service.h"
#include "storage/cache.h"
#include "transport/event_loop.h"

namespace probe::server {

class PreviewRenderer;
struct RouteSpec;

class App {
  public:
    App(const ServerOptions& options, PreviewRenderer* renderer);

    // Answers one received request on the calling thread; true when the connection may carry
    // another.
    bool serve(const ReceivedRequest& request, ResponseSink& sink);
    // The whole answer to a request the transport refused, counted in
    // probe_http_refused_total.
    std::string refusalAnswer(ReadRefusal refusal);
    // Where /healthz and /metrics read the transport's figures (connections, body bytes).
    void setTransportStats(std::function<TransportStats()> stats) {
        transportStats_ = std::move(stats);
    }

    const std::filesystem::path& webRoot() const { return statics_.root(); }
    Cache& cache() { return cache_; }

    // The handlers of the route table.
    void upload(const httplib::Request& req, httplib::Response& res,
                const httplib::ContentReader& read);
    void getProbe(const httplib::Request& req, httplib::Response& res);
    void preview(const httplib::Request& req, httplib::Response& res);
    void healthz(const httplib::Request& req, httplib::Response& res);
    void metrics(const httplib::Request& req, httplib::Response& res);
    void openapi(const httplib::Request& req, httplib::Response& res);

  private:
    void configure();
    void addRoutes();
    void serveStatic(const httplib::Request& req, httplib::Response& res);
    // False, with the 400 unknown_parameter answer, when the query has a key `route` does not
    // take.
    static bool knownQuery(const RouteSpec& route, const httplib::Request& req,
                           httplib::Response& res);
    void logRequest(const httplib::Request& req, const httplib::Response& res);
    bool authorized(const httplib::Request& req, httplib::Response& res) const;
    TransportStats transportStats() const;

    const ServerOptions& options_;
    Metrics metrics_;
    Cache cache_;
    ProbeService service_;
    StaticFiles statics_;
    HttplibBridge server_;
    std::function<TransportStats()> transportStats_;
};

}  // namespace probe::server
