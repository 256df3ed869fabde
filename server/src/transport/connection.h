// One client connection as httplib sees it (an httplib::Stream), with RequestLimiter applied to
// every byte handed to httplib's parser, and the keep-alive loop that serves it. Two kinds: an
// accepted socket (the server), and bytes in memory (the HTTP fuzz target and tests), which
// share the reading and the limits.
#pragma once

#include <httplib.h>

#include <chrono>
#include <functional>
#include <string>
#include <string_view>

#include "transport/request_limits.h"

namespace probe::server {

class Connection : public httplib::Stream {
public:
    explicit Connection(const RequestLimits& limits) : limiter_(limits) {}

    RequestLimiter& limiter() { return limiter_; }
    unsigned served() const { return served_; }  // requests answered so far
    // Bytes read from the client but not yet parsed (a pipelined next request).
    bool hasBufferedInput() const { return next_ < end_; }

    bool is_readable() const override { return hasBufferedInput(); }
    ssize_t read(char* ptr, size_t size) final;
    ssize_t write(const char* ptr, size_t size) override = 0;

    enum class Next { Request, Silent, Closed };
    // Waits up to `idle` for the first byte of a next request (keep-alive).
    virtual Next waitForRequest(std::chrono::milliseconds idle) = 0;

protected:
    // Up to `size` bytes from the client, waiting until `deadline` at most; 0 at the end of
    // the stream, -1 on an error or when the deadline passed (timedOut() then says so).
    virtual ssize_t receive(char* ptr, size_t size, RequestLimiter::Clock::time_point deadline) = 0;

private:
    friend bool serveRequest(Connection&, unsigned, const std::function<bool(bool)>&,
                             const std::function<std::string(ReadRefusal)>&);
    RequestLimiter limiter_;
    unsigned served_ = 0;
    char buffer_[16 * 1024];
    char* next_ = buffer_;
    char* end_ = buffer_;
};

// An accepted TCP socket (owned: closed by the destructor).
class SocketConnection final : public Connection {
public:
    SocketConnection(int fd, const RequestLimits& limits, std::chrono::milliseconds readTimeout,
                     std::chrono::milliseconds writeTimeout);
    ~SocketConnection() override;
    SocketConnection(const SocketConnection&) = delete;
    SocketConnection& operator=(const SocketConnection&) = delete;

    bool is_readable() const override;
    bool is_writable() const override;
    ssize_t write(const char* ptr, size_t size) override;
    void get_remote_ip_and_port(std::string& ip, int& port) const override;
    void get_local_ip_and_port(std::string& ip, int& port) const override;
    socket_t socket() const override { return fd_; }
    Next waitForRequest(std::chrono::milliseconds idle) override;

private:
    ssize_t receive(char* ptr, size_t size, RequestLimiter::Clock::time_point deadline) override;

    int fd_;
    std::chrono::milliseconds readTimeout_, writeTimeout_;
};

// A request given as bytes; what the server writes back is collected in output().
class MemoryConnection final : public Connection {
public:
    MemoryConnection(std::string_view input, const RequestLimits& limits)
        : Connection(limits), input_(input) {}

    bool is_writable() const override { return true; }
    ssize_t write(const char* ptr, size_t size) override;
    void get_remote_ip_and_port(std::string& ip, int& port) const override;
    void get_local_ip_and_port(std::string& ip, int& port) const override;
    socket_t socket() const override { return INVALID_SOCKET; }
    Next waitForRequest(std::chrono::milliseconds) override;

    const std::string& output() const { return output_; }

private:
    ssize_t receive(char* ptr, size_t size, RequestLimiter::Clock::time_point deadline) override;

    std::string_view input_;
    std::string output_;
};

// Reads and answers one request on `connection` (its first byte there, or about to be):
// `serveOne(last)` runs httplib's process_request (`last`: the connection's final request,
// answered with Connection: close) and returns false when the connection must close. A
// refusal in the request line, before httplib could answer, is answered with
// `answerRefusal`'s bytes. True when the connection may carry another request.
bool serveRequest(Connection& connection, unsigned maxRequests,
                  const std::function<bool(bool last)>& serveOne,
                  const std::function<std::string(ReadRefusal)>& answerRefusal);

}  // namespace probe::server
