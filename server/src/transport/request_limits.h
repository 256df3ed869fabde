// What one request may cost while it is received, on a clock (no sockets, so that it is tested
// with a fake one). Timeouts on what is received, after Apache's mod_reqtimeout
// (header=20-40,MinRate=500 body=20,MinRate=500) and nginx's client_body_timeout:
// - the request line: at most kMaxLineBytes (else 414); each header line too (else 431);
// - the request line and headers together: at most maxHeaderBytes (else 431), all of them
//   within headerTimeout of the first byte (else 408);
// - the body: a grace of bodyGrace from the end of the headers, extended by the bytes actually
//   received at minBodyBytesPerSecond (else 408): a client that declares 256 MB and sends a
//   byte a second is cut off after the grace, not after 4.5 hours;
// - between two reads: at most betweenReads, in the headers and the body (else 408).
#pragma once

#include <chrono>
#include <cstdint>

namespace probe::server {

struct RequestLimits {
    std::uint64_t maxHeaderBytes = 32 * 1024;
    std::chrono::milliseconds headerTimeout{20'000};
    std::chrono::milliseconds bodyGrace{20'000};
    std::uint64_t minBodyBytesPerSecond = 16 * 1024;
    std::chrono::milliseconds betweenReads{30'000};
    std::uint64_t maxBodyBytes = std::uint64_t(256) << 20;  // else 413
};

// httplib's own bound on one line (CPPHTTPLIB_REQUEST_URI_MAX_LENGTH, ..._HEADER_MAX_LENGTH),
// line end included.
inline constexpr std::uint64_t kMaxLineBytes = 8192;

// Why a request was refused while it was received (what the client is answered).
enum class ReadRefusal {
    None,
    RequestLineTooLong,  // 414
    HeaderTooLarge,      // 431
    Timeout,             // 408
    BodyTooLarge,        // 413
    Malformed,           // 400: a request line, field or framing RFC 9112 forbids (then closed)
    UnsupportedCoding,   // 501: a transfer coding other than chunked
    VersionNotSupported, // 505: HTTP-version other than 1.x
    BodyBudget,          // 503: the bodies being received fill --body-budget-mb
    TooManyConnections,  // 503: --max-connections
    TooManyFromAddress,  // 503: --max-connections-per-ip
    ShuttingDown,        // 503: the server stops (SIGTERM) before this request could be served
};

class RequestLimiter {
  public:
    using Clock = std::chrono::steady_clock;

    explicit RequestLimiter(const RequestLimits& limits) : limits_(limits) {}

    // A new request: its first byte arrived at `now`.
    void beginRequest(Clock::time_point now);
    // Header bytes arrived at `now` (counted, and their line ends found). False, with
    // refusal() set, once the header block broke a limit.
    bool headerBytes(const char* data, std::uint64_t size, Clock::time_point now);
    // The headers ended at `now`; the body follows.
    void headersDone(Clock::time_point now);
    // Body bytes arrived at `now`.
    void bodyBytes(std::uint64_t size, Clock::time_point now);

    // When the request is out of time if nothing more arrives: the phase's deadline (headers:
    // fixed; body: grace plus what arrived at the minimum rate) or the limit between two reads,
    // whichever comes first.
    Clock::time_point deadline() const;
    // True, with refusal() Timeout, when `now` is past deadline().
    bool expired(Clock::time_point now);

    ReadRefusal refusal() const { return refusal_; }
    bool inHeaders() const { return inHeaders_; }
    bool inRequestLine() const { return inHeaders_ && lines_ == 0; }
    std::uint64_t headerSize() const { return headerBytes_; }

  private:
    RequestLimits limits_;
    bool inHeaders_ = true;
    std::uint64_t headerBytes_ = 0;
    std::uint64_t lines_ = 0;      // complete lines so far
    std::uint64_t lineBytes_ = 0;  // bytes of the current line
    std::uint64_t bodyReceived_ = 0;
    Clock::time_point phaseStart_{};
    Clock::time_point lastRead_{};
    ReadRefusal refusal_ = ReadRefusal::None;
};

}  // namespace probe::server
