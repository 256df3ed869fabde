// The listening socket (httplib 0.11's own listens with a backlog of 5): bound, listening with
// SOMAXCONN and non-blocking; the event loop accepts on it.
#pragma once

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
    // Stops listening: connections not yet accepted are reset, new ones refused.
    void close();
    int port() const { return port_; }
    int fd() const { return fd_; }

  private:
    int fd_ = -1;
    int port_ = 0;
};

}  // namespace probe::server
