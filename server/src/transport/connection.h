// One accepted client socket and what the event loop keeps for it: the request being received
// (RequestReceiver), the response bytes the socket has not taken yet, and its bookkeeping
// (client address, requests served). Owned by one thread at a time: the event loop, or the
// worker that answers its complete request.
#pragma once

#include <atomic>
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
    // Parked: accepted over the per-address cap while a connection of the same address is
    // with a worker and may be closing; admitted or refused once it is back.
    enum class State { Receiving, Working, Sending, Draining, Parked };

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
    // kept for the event loop (flush()). False once the client is gone, or once the event loop
    // answered the request itself (answerInstead).
    bool write(const char* data, std::size_t size) override;
    // The event loop, while a worker holds the connection: sends `data` (an answer of its
    // own, e.g. 503 when the server stops) and ends the output, unless the worker already
    // began its response; true if it did. The worker's later writes fail.
    bool answerInstead(const char* data, std::size_t size);
    // A new request goes to a worker: its response is not begun yet.
    void newResponse() { responder_ = kNobody; }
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
    static constexpr int kNobody = 0, kWorker = 1, kEventLoop = 2;

    std::atomic<int> responder_{kNobody};  // who writes the current request's response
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
