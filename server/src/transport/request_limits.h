// What one request may cost while it is being read, the limits httplib 0.11 lacks (it keeps a
// request line of any length in memory and any number of header lines; its timeout is per
// read, so a client that trickles a byte every few seconds holds a worker for ever):
// - the request line: at most kMaxLineBytes (else 414); each header line too (else 431);
// - the request line and headers together: at most maxHeaderBytes (else 431), all of them
//   within headerTimeout of the first byte (else 408);
// - the body: at least minBodyBytesPerSecond on average after a grace of headerTimeout (else
//   408), i.e. a deadline of headerTimeout + Content-Length / rate from the end of the headers.
// Pure bookkeeping on a clock, no sockets: the socket and the in-memory connection share it.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace probe::server {

struct RequestLimits {
    std::uint64_t maxHeaderBytes = 32 * 1024;
    std::chrono::milliseconds headerTimeout{20'000};
    std::uint64_t minBodyBytesPerSecond = 16 * 1024;
    std::uint64_t maxBodyBytes = std::uint64_t(256) << 20;  // bounds a chunked body's deadline
};

// httplib's own bound on one line (CPPHTTPLIB_REQUEST_URI_MAX_LENGTH, ..._HEADER_MAX_LENGTH),
// line end included.
inline constexpr std::uint64_t kMaxLineBytes = 8192;

// Why a read was refused (what the client is answered).
enum class ReadRefusal { None, RequestLineTooLong, HeaderTooLarge, Timeout };

class RequestLimiter {
public:
    using Clock = std::chrono::steady_clock;

    explicit RequestLimiter(const RequestLimits& limits) : limits_(limits) {}

    // A new request on the connection: its first byte is there (or about to be).
    void beginRequest(Clock::time_point now);
    // The headers are parsed (httplib's pre-routing hook); the body, of `contentLength` bytes
    // (nullopt: chunked or unknown), follows.
    void headersDone(Clock::time_point now, std::optional<std::uint64_t> contentLength);

    // False, with refusal() set, once the header block broke a limit: no more bytes for it.
    bool mayRead();
    // Bytes handed to the parser (counted, and their line ends found, while in the headers).
    void consumed(const char* data, std::uint64_t size);

    // When the current phase must be over; reads wait no longer than this.
    Clock::time_point deadline() const { return deadline_; }
    // A read waited until the deadline (or the per-read timeout) in vain.
    void timedOut() { refusal_ = ReadRefusal::Timeout; }

    ReadRefusal refusal() const { return refusal_; }
    bool inHeaders() const { return inHeaders_; }
    bool inRequestLine() const { return inHeaders_ && lines_ == 0; }

private:
    RequestLimits limits_;
    bool inHeaders_ = true;
    std::uint64_t headerBytes_ = 0;
    std::uint64_t lines_ = 0;      // complete lines so far
    std::uint64_t lineBytes_ = 0;  // bytes of the current line
    Clock::time_point deadline_ = Clock::time_point::max();
    ReadRefusal refusal_ = ReadRefusal::None;
};

}  // namespace probe::server
