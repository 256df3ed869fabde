// What the transport hands to the HTTP layer: one whole request as received (its bytes, where
// its body starts) and where its response goes. The HTTP layer parses and answers it; the
// transport never waits on the client for it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <string>
#include <string_view>

namespace probe::server {

// Where a response's bytes go (a socket through the event loop, or memory).
class ResponseSink {
  public:
    virtual ~ResponseSink() = default;
    // False once the client is gone (the rest of the response is dropped).
    virtual bool write(const char* data, std::size_t size) = 0;
};

struct ReceivedRequest {
    std::string_view bytes;      // request line, headers and body
    std::size_t headerSize = 0;  // where the body starts
    bool chunked = false;        // the body is in chunked framing
    // Hex SHA-256 of the body's bytes (a chunked body's data), taken while they arrived, and
    // the milliseconds it took; empty without a body.
    std::string_view bodySha256;
    double bodyHashMs = 0.0;
    std::string_view remoteIp;
    int remotePort = 0;
    std::chrono::steady_clock::time_point headersAt{};  // when the headers were in
    bool last = false;  // the connection's final request (answered with close)
    // Set once the server drains (SIGTERM): a response not yet begun says Connection: close.
    const std::atomic<bool>* draining = nullptr;
    std::string_view body() const { return bytes.substr(headerSize); }
};

}  // namespace probe::server
