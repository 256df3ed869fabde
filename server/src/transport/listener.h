// The listening socket and its accept loop (httplib 0.11's own loop cannot hand its sockets to
// our Connection, and listens with a backlog of 5). Each accepted socket goes to a callback.
#pragma once

#include <atomic>
#include <functional>
#include <string>

namespace probe::server {

class Listener {
public:
    Listener() = default;
    ~Listener();
    Listener(const Listener&) = delete;
    Listener& operator=(const Listener&) = delete;

    // Binds and listens on host:port (port 0: any free one). Empty on success, else why not.
    std::string open(const std::string& host, int port);
    int port() const { return port_; }

    // Accepts until stop(), handing each connected socket (TCP_NODELAY set) to `accepted`,
    // which owns it from then on.
    void run(const std::function<void(int fd)>& accepted);
    // From any thread: run() returns soon after.
    void stop();

private:
    int fd_ = -1;
    int port_ = 0;
    std::atomic<bool> stopping_{false};
};

}  // namespace probe::server
