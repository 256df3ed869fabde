// The one thread that talks to clients. It accepts, receives each request whole (request line,
// headers and body, RequestReceiver) and only then hands it to a worker; it sends what a
// worker's response could not write at once, without waiting; and it cuts off what is too
// slow: the receive deadlines (408), a keep-alive connection silent for too long, a reader
// that takes nothing for --write-timeout. A worker therefore never waits on a client, and a
// thousand clients that trickle hold a thousand descriptors and small buffers, no threads.
// It enforces the connection caps (503) and the body budget (503). A connection counts under
// its address's cap until it is closed; a new one over the cap waits (parked, unread) while a
// connection of its address is with a worker and may be closing, so that a client that
// reconnects when the server closes never holds more than the cap in its own view.
// shutdown() drains: the listener closes at once, idle connections close, requests under way
// finish (answered with close) within the drain timeout; then what is still being received
// or computed is answered 503 with close.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "transport/body_budget.h"
#include "transport/connection.h"
#include "transport/connection_caps.h"
#include "transport/listener.h"
#include "transport/receive_buffer.h"

namespace probe::server {

struct EventLoopConfig {
    RequestLimits limits;
    std::chrono::milliseconds keepAliveIdle{5000};   // silent between requests, then closed
    std::chrono::milliseconds writeTimeout{30'000};  // no byte taken by the client, then closed
    std::chrono::milliseconds linger{2000};          // reading what follows a refusal
    unsigned keepAliveRequests = 1000;               // requests per connection
    std::size_t maxConnections = 1024;
    std::size_t maxConnectionsPerAddress = 64;
    bool trustProxy = false;            // per-address cap by X-Forwarded-For
    std::uint64_t bodyBudgetBytes = 0;  // 0: unbounded
    std::size_t bufferPoolBytes = std::size_t(64) << 20;
};

// Answers one complete request (on a worker); true when the connection may carry another.
using RequestHandler = std::function<bool(const ReceivedRequest&, ResponseSink&)>;
// The bytes that answer a refused request (and counts it).
using RefusalAnswer = std::function<std::string(ReadRefusal)>;
// Runs a task on a worker thread.
using Dispatch = std::function<void(std::function<void()>)>;

struct TransportStats {
    std::size_t connections = 0;   // open and counted
    std::size_t sending = 0;       // with response bytes the client has not taken yet
    std::uint64_t bodyBytes = 0;   // request bodies held in memory
    std::uint64_t bodyBudget = 0;  // their bound (0: none)
    std::size_t maxConnections = 0;
};

class EventLoop {
  public:
    EventLoop(EventLoopConfig config, Dispatch dispatch, RequestHandler handle,
              RefusalAnswer answer);
    ~EventLoop();
    EventLoop(const EventLoop&) = delete;
    EventLoop& operator=(const EventLoop&) = delete;

    // Serves `listener` until stop(), or until a shutdown() drained.
    void run(Listener& listener);
    // From any thread: run() returns soon after; connections still with a worker are closed
    // when it gives them back.
    void stop();
    // From any thread: stops accepting (the listener is closed) and drains: run() returns once
    // no connection is left, or soon after `timeout` (what is left is answered 503).
    void shutdown(std::chrono::milliseconds timeout);
    // After run(): whether every request under way at shutdown() was answered by its handler.
    bool drainedCleanly() const { return !drainExpired_; }
    TransportStats stats() const;

  private:
    using Clock = Connection::Clock;
    void acceptAll(Clock::time_point now);
    void readFrom(Connection& c, Clock::time_point now);
    void writeTo(Connection& c, Clock::time_point now);
    void drain(Connection& c, Clock::time_point now);
    // After a response (or a resume): dispatch a pipelined request, or wait for the next one.
    void afterResponse(Connection& c, Clock::time_point now);
    void toWorker(Connection& c);
    void resumed(std::unique_ptr<Connection> c, Clock::time_point now);
    void refuse(Connection& c, ReadRefusal why, Clock::time_point now);
    void sweep(Clock::time_point now);
    void watch(Connection& c, std::uint32_t events);
    void close(int fd);
    void takeResumed(Clock::time_point now);
    // A connection over its address's cap, while one of that address is with a worker.
    bool park(Connection& c, const std::string& key, Clock::time_point now);
    // Parked connections of `key`: admitted where the cap has room, refused where no
    // connection of `key` is with a worker any more.
    void reviewParked(const std::string& key, Clock::time_point now);
    bool workingFrom(const std::string& key) const;
    void beginShutdown(Clock::time_point now);
    void expireShutdown(Clock::time_point now);
    // Whether run() is done draining.
    bool drained(Clock::time_point now) const;

    const EventLoopConfig config_;
    const Dispatch dispatch_;
    const RequestHandler handle_;
    const RefusalAnswer answer_;
    BodyBudget budget_;
    BufferPool pool_;
    ConnectionCaps caps_;
    int epoll_ = -1;
    int wake_ = -1;
    int listen_ = -1;
    Listener* listener_ = nullptr;
    bool acceptPaused_ = false;
    Clock::time_point acceptResume_{};
    std::unordered_map<int, std::unique_ptr<Connection>> connections_;  // all but Working
    std::unordered_map<int, Connection*> working_;  // with a worker (owned by it)
    std::vector<int> parked_;                       // State::Parked, oldest first
    std::size_t draining_ = 0;  // of them in State::Draining
    std::atomic<std::size_t> openCount_{0};
    std::atomic<std::size_t> sendingCount_{0};  // as of the last sweep

    mutable std::mutex resumeMutex_;
    std::vector<std::unique_ptr<Connection>> resumed_;
    std::atomic<bool> stopping_{false};

    // shutdown(): requested (any thread; the requests received from then on are the last of
    // their connections), begun and expired (the event loop's thread).
    std::atomic<bool> shutdownRequested_{false};
    std::chrono::milliseconds drainTimeout_{0};  // under resumeMutex_
    bool shuttingDown_ = false;
    bool drainExpired_ = false;
    Clock::time_point drainDeadline_{};
    Clock::time_point exitDeadline_{};  // after expiry: the 503s' last moment to go out
};

}  // namespace probe::server
