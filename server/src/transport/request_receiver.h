// Receives one HTTP/1.1 request at a time into one ReceiveBuffer: the request line, the
// headers and the whole body, up to --max-upload-mb, before any worker sees it. It checks the
// syntax RFC 9112 puts on the request's head and framing (message_syntax.h: each line as it
// ends, so that "GET /" or a bad field is refused at once; Host; Content-Length against
// Transfer-Encoding; chunk lines), leaves the rest of the parsing to httplib, and applies
// every limit while the bytes arrive: RequestLimiter's
// sizes and deadlines, the body limit (413) and the BodyBudget (503). Bytes that follow a
// request (a pipelined next one) are kept for it. No sockets and an explicit clock, so that
// the same code serves the event loop, the in-memory connection and the unit tests.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "probe/sha256.h"
#include "transport/body_budget.h"
#include "transport/receive_buffer.h"
#include "transport/request_limits.h"

namespace probe::server {

class RequestReceiver {
  public:
    using Clock = RequestLimiter::Clock;
    enum class State {
        Waiting,   // no byte of a next request yet
        Headers,   // the request line and headers are arriving
        Body,      // the body is arriving
        Complete,  // request() holds the whole request
        Refused,   // refusal() says why; nothing more is read
    };

    RequestReceiver(const RequestLimits& limits, BodyBudget& budget, BufferPool& pool);
    ~RequestReceiver();
    RequestReceiver(const RequestReceiver&) = delete;
    RequestReceiver& operator=(const RequestReceiver&) = delete;

    // Where the next read writes, and how much it may take (empty when no more bytes are
    // wanted now: the request is complete or refused). A body with a Content-Length is read
    // up to its end, never into the next request.
    std::span<char> space();
    // `n` bytes were written at the start of space(), at `now`.
    void received(std::size_t n, Clock::time_point now);
    // Copies bytes in (the in-memory connection); how many of them were taken.
    std::size_t feed(std::string_view bytes, Clock::time_point now);

    // When the request is out of time if nothing more arrives (Headers and Body only).
    Clock::time_point deadline() const { return limiter_.deadline(); }
    // Refuses with Timeout, and says so, when `now` is past deadline() (Headers and Body).
    bool expire(Clock::time_point now);
    // Refuses the request (a cap decided outside, e.g. per client address).
    void refuse(ReadRefusal why);

    State state() const { return state_; }
    ReadRefusal refusal() const { return refusal_; }
    bool inRequestLine() const { return limiter_.inRequestLine(); }
    // Bytes of the current request so far, and of a pipelined next one already read.
    bool hasBytes() const { return buffer_.size() > 0; }

    // Once the headers are in: whether the client waits for "100 Continue" before it sends
    // the body (true until takeContinue()).
    bool wantsContinue() const { return wantsContinue_; }
    void takeContinue() { wantsContinue_ = false; }
    // The last address of X-Forwarded-For (the one the proxy in front of us appended); empty
    // without the header.
    const std::string& forwardedFor() const { return forwardedFor_; }

    // Complete: the request's bytes, where its body starts, and whether it is chunked.
    std::string_view request() const { return {buffer_.data(), requestSize_}; }
    std::size_t headerSize() const { return headerSize_; }
    bool chunked() const { return framing_ == Framing::Chunked; }
    // Complete: the connection ends after this request: Connection: close, or HTTP/1.0
    // (whose keep-alive httplib does not keep reliably: closed, and said so).
    bool lastOfConnection() const { return closeOption_ || minorVersion_ == 0; }
    // Complete: the lower-case hex SHA-256 of the body's bytes (a chunked body's data, without
    // its framing), taken while they arrived; empty for a request without a body. And the
    // milliseconds spent hashing.
    const std::string& bodySha256() const { return bodyDigest_; }
    double bodyHashMs() const { return bodyHashMs_; }
    Clock::time_point headersAt() const { return headersAt_; }

    // The current request's body is no longer needed (its response is being written): its
    // charge goes back to the budget now, before the client can send its next request.
    void releaseBody();
    // The current request was answered: its body's budget is given back, and what followed
    // it (at `now`) becomes the next request. The buffer goes back to the pool when empty.
    void next(Clock::time_point now);

  private:
    enum class Framing { None, Length, Chunked };
    enum class Chunk { Size, Data, DataEnd, Trailer };

    // A block of at least `capacity` bytes (from the pool), the bytes so far copied in.
    void grow(std::size_t capacity);
    void advance(std::size_t from, Clock::time_point now);
    void scanHeaders(std::size_t from, Clock::time_point now);
    // False while a lone CR leaves it open; `dropped`: the bytes taken off the front.
    bool skipLeadingEmptyLine(std::size_t& dropped);
    // The request line (the head's first line) or a field line, as it ends.
    ReadRefusal checkHeadLine(std::string_view line);
    void headersEnded(Clock::time_point now);
    bool parseFraming();
    bool refuseFraming(ReadRefusal why);
    // The options of a Connection header line (close).
    void noteConnectionOptions(std::string_view value);
    void bodyArrived(std::size_t from, Clock::time_point now);
    void scanChunks(std::size_t from);
    void complete(std::size_t size);
    void hashBody(const char* data, std::size_t size);
    void fail(ReadRefusal why);

    RequestLimiter limiter_;
    const RequestLimits limits_;
    BodyBudget& budget_;
    BufferPool& pool_;
    ReceiveBuffer buffer_;
    State state_ = State::Waiting;
    ReadRefusal refusal_ = ReadRefusal::None;

    std::size_t lineStart_ = 0;    // headers: where the current line starts
    std::size_t headLines_ = 0;    // headers: lines so far, the request line included
    int minorVersion_ = 1;         // HTTP/1.x of the request line
    bool frontChecked_ = false;    // a leading empty line was looked for
    bool closeOption_ = false;     // Connection: close
    std::size_t headerSize_ = 0;   // request line and headers, blank line included
    std::size_t requestSize_ = 0;  // Complete: the whole request
    Framing framing_ = Framing::None;
    std::uint64_t contentLength_ = 0;
    std::uint64_t charged_ = 0;  // body bytes charged to the budget
    bool wantsContinue_ = false;
    std::string forwardedFor_;
    Clock::time_point headersAt_{};
    Sha256 bodyHash_;         // of the body bytes so far
    std::string bodyDigest_;  // Complete: of the whole body
    double bodyHashMs_ = 0.0;

    // Chunked framing, scanned as it arrives.
    Chunk chunk_ = Chunk::Size;
    std::size_t chunkPos_ = 0;     // next byte to scan
    std::uint64_t chunkLeft_ = 0;  // data bytes left in the current chunk
    std::uint64_t chunkData_ = 0;  // data bytes of all chunks
    std::uint64_t chunkLine_ = 0;  // bytes of the current size or trailer line
    bool chunkDigits_ = false;     // the size line has a digit
    bool chunkExtension_ = false;  // past the ';' of a chunk extension
    bool chunkSpace_ = false;      // whitespace after the size's digits
    bool chunkCR_ = false;         // a CR that must be followed by LF
    std::size_t trailerLineStart_ = 0;
    std::uint64_t trailerBytes_ = 0;
};

}  // namespace probe::server
