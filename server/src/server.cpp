#include "server.h"

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "http/access_log.h"
#include "http/app.h"
#include "service/preview.h"
#include "transport/event_loop.h"
#include "transport/listener.h"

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

// Keep-alive: requests per connection (nginx's keepalive_requests) and how long a silent
// connection stays open.
constexpr unsigned kKeepAliveRequests = 1000;
constexpr std::chrono::milliseconds kKeepAliveIdle{5000};
// Descriptors kept for everything but clients (cache files, the epoll and event fds, EGL).
constexpr rlim_t kReservedDescriptors = 64;

// The soft descriptor limit raised to the hard one (a server wants all it may have); returns it.
rlim_t raiseDescriptorLimit() {
    rlimit l{};
    if (::getrlimit(RLIMIT_NOFILE, &l) != 0) return 1024;
    if (l.rlim_cur < l.rlim_max) {
        rlimit raised = l;
        raised.rlim_cur = l.rlim_max;
        if (::setrlimit(RLIMIT_NOFILE, &raised) == 0) l = raised;
    }
    return l.rlim_cur;
}

RequestLimits requestLimits(const ServerOptions& o) {
    RequestLimits l;
    l.maxHeaderBytes = std::uint64_t(o.maxHeaderKb) << 10;
    l.headerTimeout = std::chrono::seconds(o.headerTimeoutS);
    l.bodyGrace = std::chrono::seconds(o.headerTimeoutS);
    l.minBodyBytesPerSecond = std::uint64_t(o.minUploadRateKb) << 10;
    l.betweenReads = std::chrono::seconds(o.readTimeoutS);
    l.maxBodyBytes = o.maxUploadMb << 20;
    return l;
}

EventLoopConfig loopConfig(const ServerOptions& o, rlim_t descriptors) {
    EventLoopConfig c;
    c.limits = requestLimits(o);
    c.keepAliveIdle = kKeepAliveIdle;
    c.writeTimeout = std::chrono::seconds(o.writeTimeoutS);
    c.keepAliveRequests = kKeepAliveRequests;
    c.maxConnections = o.maxConnections != 0 ? o.maxConnections
                                             : std::size_t(descriptors > 2 * kReservedDescriptors
                                                               ? descriptors - kReservedDescriptors
                                                               : kReservedDescriptors);
    c.maxConnectionsPerAddress = o.maxConnectionsPerIp;
    c.trustProxy = o.trustProxy;
    c.bodyBudgetBytes = o.bodyBudgetMb << 20;
    return c;
}

}  // namespace

static int serve(App& app, const ServerOptions& options, PreviewRenderer* renderer) {
    // SIGINT/SIGTERM are taken by a waiting thread (no handler, no globals).
    const sigset_t stopSignals = stopSignalSet();
    blockStopSignals();
    const rlim_t descriptors = raiseDescriptorLimit();

    Listener listener;
    if (const std::string error = listener.open(options.host, options.port); !error.empty()) {
        logLine({{"level", "error"},
                 {"msg", "cannot listen"},
                 {"host", options.host},
                 {"port", options.port},
                 {"error", error}});
        return 1;
    }
    const EventLoopConfig config = loopConfig(options, descriptors);
    // Workers run complete requests only: the event loop receives them and sends what the
    // client does not take at once.
    httplib::ThreadPool workers(httpThreads(options));
    EventLoop loop(
        config, [&](std::function<void()> task) { workers.enqueue(std::move(task)); },
        [&](const ReceivedRequest& request, ResponseSink& sink) {
            return app.serve(request, sink);
        },
        [&](ReadRefusal refusal) { return app.refusalAnswer(refusal); });
    app.setTransportStats([&] { return loop.stats(); });

    // The first stop signal drains (the listener closes at once; requests under way get
    // --drain-timeout-s), a second one exits at once.
    std::atomic<bool> finished{false};
    std::thread stopper([&] {
        int sig = 0;
        sigwait(&stopSignals, &sig);
        if (finished) return;
        logLine({{"level", "info"},
                 {"msg", "stopping"},
                 {"signal", sig},
                 {"drain_timeout_s", options.drainTimeoutS}});
        loop.shutdown(std::chrono::seconds(options.drainTimeoutS));
        sigwait(&stopSignals, &sig);
        if (finished) return;
        logLine({{"level", "warning"}, {"msg", "stopped at once"}, {"signal", sig}});
        std::_Exit(128 + sig);
    });
    const int port = listener.port();
    logLine({{"level", "info"},
             {"msg", "listening"},
             {"url", "http://" + options.host + ":" + std::to_string(port)},
             {"port", port},
             {"cache_dir", app.cache().dir().string()},
             {"cache_writable", app.cache().writable()},
             {"web_root", app.webRoot().string()},
             {"threads", httpThreads(options)},
             {"compute_threads", computeThreads(options)},
             {"queue", options.queue},
             {"max_connections", config.maxConnections},
             {"max_connections_per_ip", config.maxConnectionsPerAddress},
             {"body_budget_bytes", config.bodyBudgetBytes}});
    // Listening: connections wait in the backlog while the renderer starts in the background.
    if (renderer) renderer->start();
    loop.run(listener);  // until the stop signal and the drain
    if (!loop.drainedCleanly()) {
        // Requests still computing were answered 503; their computations are not waited for.
        logLine({{"level", "warning"},
                 {"msg", "stopped"},
                 {"drain", "timed out"},
                 {"drain_timeout_s", options.drainTimeoutS}});
        std::_Exit(1);
    }
    workers.shutdown();  // answers the requests already received, then joins
    app.setTransportStats(nullptr);
    finished = true;
    pthread_kill(stopper.native_handle(), SIGTERM);  // wakes the waiter if it still waits
    stopper.join();
    logLine({{"level", "info"}, {"msg", "stopped"}});
    return 0;
}

int runServer(const ServerOptions& options, PreviewRenderer* renderer) {
    App app(options, renderer);
    return serve(app, options, renderer);
}

InProcessServer::InProcessServer(const ServerOptions& options)
    : options_(std::make_unique<ServerOptions>(options)),
      app_(std::make_unique<App>(*options_, nullptr)) {}

InProcessServer::~InProcessServer() = default;

namespace {

class MemorySink final : public ResponseSink {
  public:
    bool write(const char* data, std::size_t size) override {
        out.append(data, size);
        return true;
    }
    std::string out;
};

}  // namespace

std::string InProcessServer::exchange(std::string_view input) {
    const RequestLimits limits = requestLimits(*options_);
    BodyBudget budget(options_->bodyBudgetMb << 20);
    BufferPool pool(64 * 1024, 0);
    RequestReceiver receiver(limits, budget, pool);
    MemorySink sink;
    const auto now = RequestLimiter::Clock::now();
    for (unsigned served = 1;; ++served) {
        input.remove_prefix(receiver.feed(input, now));
        if (receiver.state() == RequestReceiver::State::Refused) {
            sink.out += app_->refusalAnswer(receiver.refusal());
            break;
        }
        if (receiver.state() != RequestReceiver::State::Complete) break;  // the input ended
        ReceivedRequest request;
        request.bytes = receiver.request();
        request.headerSize = receiver.headerSize();
        request.chunked = receiver.chunked();
        request.bodySha256 = receiver.bodySha256();
        request.bodyHashMs = receiver.bodyHashMs();
        request.remoteIp = "127.0.0.1";
        request.remotePort = 1;
        request.headersAt = receiver.headersAt();
        request.last = served >= kKeepAliveRequests || receiver.lastOfConnection();
        if (!app_->serve(request, sink) || request.last) break;
        receiver.next(now);
    }
    return sink.out;
}

}  // namespace probe::server
