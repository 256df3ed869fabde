// One accepted client socket and what the event loop keeps for it: the request being received
// (RequestReceiver), the response bytes the socket has not taken yet, and its bookkeeping
// (client address, requests served). Owned by one thread at a time: the event loop, or the
// worker that answers its complete request.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "transport/received_request.h"
#include "transport/request_receiver.h"

namespace probe::server {

class Connection final : public ResponseSink {
  public:
    using Clock = RequestLimiter::Clock;
    enum class State { Receiving, Working, Sending, Draining };

    Connection(int fd, std::string peerIp, int peerPort, const RequestLimits& limits,
               BodyBudget& budget, BufferPool& pool);
    ~Connection() override;  // closes the socket
    Connection(const Connection&) = delete;
    Connection& operator=(const Connection&) = delete;

    int fd() const { return fd_; }
    const std::string& peerIp() const { return peerIp_; }
    int peerPort() const { return peerPort_; }
    RequestReceiver& receiver() { return receiver_; }

    // Response bytes: sent at once as far as the socket takes them without waiting, the rest
    // kept for the event loop (flush()). False once the client is gone.
    bool write(const char* data, std::size_t size) override;
    // The same for an interim answer ("100 Continue") while the request is still arriving.
    bool writeInterim(const char* data, std::size_t size);
    bool hasPendingOutput() const { return sent_ < pending_.size(); }
    enum class Flush { Done, Blocked, Failed };
    // Sends what is pending without waiting.
    Flush flush();
    // Stops sending (the response is complete) and reading is left to drain.
    void shutdownWrite();
    // Makes the close a reset: what the socket still holds for the client is dropped (a
    // client that stopped reading gets nothing more).
    void abort();

    State state = State::Receiving;
    bool registered = false;    // in the event loop's epoll set
    std::uint32_t events = 0;   // the epoll events it is registered for
    std::string addressKey;     // what ConnectionCaps counts it under
    bool counted = false;       // counted by ConnectionCaps
    unsigned served = 0;        // requests answered
    bool closeAfter = false;    // close once the pending output is sent
    Clock::time_point since{};  // Receiving: idle since; Sending: last progress; Draining: end

  private:
    bool queue(const char* data, std::size_t size);

    int fd_;
    std::string peerIp_;
    int peerPort_;
    RequestReceiver receiver_;
    std::string pending_;
    std::size_t sent_ = 0;
    bool failed_ = false;
    bool aborted_ = false;
};

}  // namespace probe::server
