// Connections between requests (keep-alive, or just accepted and not yet sending), waited on by
// one epoll thread instead of a worker thread each: a silent connection costs a descriptor and
// its buffer, never a worker. One that becomes readable is handed back (to the workers' queue,
// behind those already waiting); one silent for `idle` is closed.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <unordered_map>

#include "transport/connection.h"

namespace probe::server {

class IdleConnections {
public:
    using Resume = std::function<void(std::unique_ptr<SocketConnection>)>;

    IdleConnections(std::chrono::milliseconds idle, Resume resume);
    ~IdleConnections();
    IdleConnections(const IdleConnections&) = delete;
    IdleConnections& operator=(const IdleConnections&) = delete;

    // From any thread. One with a request already buffered is resumed at once; after stop()
    // the connection is closed at once.
    void park(std::unique_ptr<SocketConnection> connection);
    // Closes every parked connection and joins the thread; resume is not called after it.
    void stop();
    std::size_t size() const;

private:
    struct Parked {
        std::unique_ptr<SocketConnection> connection;
        std::chrono::steady_clock::time_point since;
    };
    void loop();
    void closeExpired(std::chrono::steady_clock::time_point now);

    const std::chrono::milliseconds idle_;
    const Resume resume_;
    int epoll_ = -1;
    int wake_ = -1;  // eventfd: stop() wakes the loop
    mutable std::mutex mutex_;
    std::unordered_map<int, Parked> parked_;
    std::atomic<bool> stopping_{false};
    std::thread thread_;
};

}  // namespace probe::server
