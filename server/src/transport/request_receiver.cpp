#include "transport/request_receiver.h"
#include "probe/elapsed.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstring>

namespace probe::server {
namespace {

// A header block's first read, and how much more each further read may take.
constexpr std::size_t kHeaderChunk = 4096;
// A body is read in reads of at most this much where its end is not known (chunked).
constexpr std::size_t kChunkedRead = 64 * 1024;
// The buffer reserved at the end of the headers covers a Content-Length up to this; a larger
// body grows the buffer as it arrives (a client that declares 256 MB and sends nothing gets
// no 256 MB block), by doubling.
constexpr std::size_t kReserveUpFront = std::size_t(32) << 20;
// One chunk-size line (digits and extensions).
constexpr std::uint64_t kMaxChunkLine = 4096;

bool equalsIgnoreCase(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        char x = a[i], y = b[i];
        if (x >= 'A' && x <= 'Z') x = char(x - 'A' + 'a');
        if (y >= 'A' && y <= 'Z') y = char(y - 'A' + 'a');
        if (x != y) return false;
    }
    return true;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
        s.remove_suffix(1);
    return s;
}

// The last comma-separated element of a header value.
std::string_view lastElement(std::string_view value) {
    const std::size_t comma = value.rfind(',');
    return trim(comma == std::string_view::npos ? value : value.substr(comma + 1));
}

int hexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

}  // namespace

RequestReceiver::RequestReceiver(const RequestLimits& limits, BodyBudget& budget, BufferPool& pool)
    : limiter_(limits), limits_(limits), budget_(budget), pool_(pool) {}

RequestReceiver::~RequestReceiver() {
    releaseBody();
    pool_.give(std::move(buffer_));
}

std::span<char> RequestReceiver::space() {
    std::size_t want = 0;
    switch (state_) {
        case State::Waiting:
        case State::Headers:
            want = kHeaderChunk;
            break;
        case State::Body:
            if (framing_ == Framing::Length) {
                const std::uint64_t total = headerSize_ + contentLength_;
                const std::size_t left = static_cast<std::size_t>(total - buffer_.size());
                if (buffer_.room() == 0)  // a body larger than the up-front reservation
                    grow(std::min<std::size_t>(static_cast<std::size_t>(total),
                                               2 * buffer_.capacity()));
                return {buffer_.end(), std::min(left, buffer_.room())};
            }
            want = kChunkedRead;
            break;
        case State::Complete:
        case State::Refused:
            return {};
    }
    if (buffer_.room() < want) grow(std::max(buffer_.size() + want, 2 * buffer_.capacity()));
    return {buffer_.end(), std::min(buffer_.room(), want)};
}

void RequestReceiver::grow(std::size_t capacity) {
    if (capacity <= buffer_.capacity()) return;
    ReceiveBuffer bigger = pool_.take(capacity);
    if (buffer_.size() > 0) std::memcpy(bigger.data(), buffer_.data(), buffer_.size());
    bigger.commit(buffer_.size());
    pool_.give(std::move(buffer_));
    buffer_ = std::move(bigger);
}

void RequestReceiver::received(std::size_t n, Clock::time_point now) {
    if (n == 0 || state_ == State::Complete || state_ == State::Refused) return;
    const std::size_t from = buffer_.size();
    buffer_.commit(n);
    advance(from, now);
}

std::size_t RequestReceiver::feed(std::string_view bytes, Clock::time_point now) {
    std::size_t taken = 0;
    while (taken < bytes.size()) {
        const std::span<char> room = space();
        if (room.empty()) break;
        const std::size_t n = std::min(room.size(), bytes.size() - taken);
        std::memcpy(room.data(), bytes.data() + taken, n);
        received(n, now);
        taken += n;
    }
    return taken;
}

void RequestReceiver::advance(std::size_t from, Clock::time_point now) {
    if (state_ == State::Waiting) {
        limiter_.beginRequest(now);
        state_ = State::Headers;
        lineStart_ = 0;
    }
    if (state_ == State::Headers) scanHeaders(from, now);
    if (state_ == State::Body) bodyArrived(std::max(from, headerSize_), now);
}

void RequestReceiver::scanHeaders(std::size_t from, Clock::time_point now) {
    const char* data = buffer_.data();
    for (std::size_t i = from; i < buffer_.size(); ++i) {
        if (data[i] != '\n') continue;
        const std::size_t lineLength = i - lineStart_;  // without the '\n'
        const bool blank = lineLength == 0 || (lineLength == 1 && data[lineStart_] == '\r');
        lineStart_ = i + 1;
        if (!blank) continue;
        // The blank line: the header block ends here.
        if (!limiter_.headerBytes(data + from, i + 1 - from, now)) return fail(limiter_.refusal());
        headerSize_ = i + 1;
        return headersEnded(now);
    }
    if (!limiter_.headerBytes(data + from, buffer_.size() - from, now)) fail(limiter_.refusal());
}

void RequestReceiver::headersEnded(Clock::time_point now) {
    headersAt_ = now;
    limiter_.headersDone(now);
    if (!parseFraming()) return;
    if (framing_ == Framing::Length && contentLength_ > limits_.maxBodyBytes)
        return fail(ReadRefusal::BodyTooLarge);
    if (framing_ == Framing::None || (framing_ == Framing::Length && contentLength_ == 0)) {
        wantsContinue_ = false;
        return complete(headerSize_);
    }
    // A new body while the budget is already spent waits in no buffer: 503 at once.
    if (budget_.full()) return fail(ReadRefusal::BodyBudget);
    if (framing_ == Framing::Length)
        grow(headerSize_ +
             static_cast<std::size_t>(std::min<std::uint64_t>(contentLength_, kReserveUpFront)));
    state_ = State::Body;
    bodyHash_ = Sha256();
    bodyHashMs_ = 0.0;
    chunk_ = Chunk::Size;
    chunkPos_ = headerSize_;
    chunkLeft_ = chunkData_ = chunkLine_ = trailerBytes_ = 0;
    chunkDigits_ = chunkExtension_ = false;
}

bool RequestReceiver::parseFraming() {
    framing_ = Framing::None;
    contentLength_ = 0;
    wantsContinue_ = false;
    forwardedFor_.clear();
    bool haveLength = false, chunked = false, otherCoding = false;
    const std::string_view block(buffer_.data(), headerSize_);
    std::size_t pos = block.find('\n');  // past the request line
    while (pos != std::string_view::npos && pos + 1 < block.size()) {
        const std::size_t start = pos + 1;
        pos = block.find('\n', start);
        const std::string_view line =
            block.substr(start, (pos == std::string_view::npos ? block.size() : pos) - start);
        const std::size_t colon = line.find(':');
        if (colon == std::string_view::npos) continue;  // httplib decides what that means
        const std::string_view name = trim(line.substr(0, colon));
        const std::string_view value = trim(line.substr(colon + 1));
        if (equalsIgnoreCase(name, "Content-Length")) {
            std::uint64_t n = 0;
            auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
            if (ec != std::errc() || end != value.data() + value.size() || value.empty() ||
                (haveLength && n != contentLength_)) {
                fail(ReadRefusal::Malformed);
                return false;
            }
            haveLength = true;
            contentLength_ = n;
        } else if (equalsIgnoreCase(name, "Transfer-Encoding")) {
            if (equalsIgnoreCase(lastElement(value), "chunked"))
                chunked = true;
            else
                otherCoding = true;
        } else if (equalsIgnoreCase(name, "Expect")) {
            wantsContinue_ = equalsIgnoreCase(value, "100-continue");
        } else if (equalsIgnoreCase(name, "X-Forwarded-For")) {
            forwardedFor_ = std::string(lastElement(value));
        }
    }
    if (otherCoding) {  // a coding httplib cannot undo: the body's end is unknown
        fail(ReadRefusal::Malformed);
        return false;
    }
    // Chunked wins over a Content-Length (RFC 9112, 6.3), as it does in httplib.
    framing_ = chunked ? Framing::Chunked : haveLength ? Framing::Length : Framing::None;
    return true;
}

void RequestReceiver::bodyArrived(std::size_t from, Clock::time_point now) {
    if (buffer_.size() <= from) return;
    const std::uint64_t arrived = buffer_.size() - from;
    if (!budget_.tryCharge(arrived, charged_)) return fail(ReadRefusal::BodyBudget);
    charged_ += arrived;
    limiter_.bodyBytes(arrived, now);
    if (framing_ == Framing::Length) {
        // The read that ended the headers may hold more than the body (a pipelined request).
        const std::uint64_t total = headerSize_ + contentLength_;
        const std::size_t end =
            static_cast<std::size_t>(std::min<std::uint64_t>(buffer_.size(), total));
        if (end > from) hashBody(buffer_.data() + from, end - from);
        if (buffer_.size() >= total) complete(static_cast<std::size_t>(total));
        return;
    }
    scanChunks(from);
}

void RequestReceiver::scanChunks(std::size_t from) {
    const char* data = buffer_.data();
    std::size_t i = std::max(from, chunkPos_);
    while (i < buffer_.size()) {
        const char c = data[i];
        switch (chunk_) {
            case Chunk::Size:
                ++i;
                if (++chunkLine_ > kMaxChunkLine) return fail(ReadRefusal::Malformed);
                if (c == '\n') {
                    if (!chunkDigits_) return fail(ReadRefusal::Malformed);
                    if (chunkData_ + chunkLeft_ > limits_.maxBodyBytes)
                        return fail(ReadRefusal::BodyTooLarge);
                    chunk_ = chunkLeft_ == 0 ? Chunk::Trailer : Chunk::Data;
                    chunkLine_ = 0;
                    chunkDigits_ = chunkExtension_ = false;
                } else if (c == ';') {
                    chunkExtension_ = true;
                } else if (!chunkExtension_ && c != '\r' && c != ' ' && c != '\t') {
                    const int d = hexDigit(c);
                    if (d < 0) return fail(ReadRefusal::Malformed);
                    if (chunkLeft_ > (limits_.maxBodyBytes >> 4))
                        return fail(ReadRefusal::BodyTooLarge);
                    chunkLeft_ = chunkLeft_ * 16 + std::uint64_t(d);
                    chunkDigits_ = true;
                }
                break;
            case Chunk::Data: {
                const std::uint64_t n = std::min<std::uint64_t>(chunkLeft_, buffer_.size() - i);
                hashBody(data + i, static_cast<std::size_t>(n));
                i += static_cast<std::size_t>(n);
                chunkLeft_ -= n;
                chunkData_ += n;
                if (chunkData_ > limits_.maxBodyBytes) return fail(ReadRefusal::BodyTooLarge);
                if (chunkLeft_ == 0) chunk_ = Chunk::DataEnd;
                break;
            }
            case Chunk::DataEnd:  // the CRLF after a chunk's data
                ++i;
                if (c == '\n')
                    chunk_ = Chunk::Size;
                else if (c != '\r')
                    return fail(ReadRefusal::Malformed);
                break;
            case Chunk::Trailer:  // trailer fields, then a blank line
                ++i;
                if (++trailerBytes_ > limits_.maxHeaderBytes)
                    return fail(ReadRefusal::HeaderTooLarge);
                if (c != '\n') {
                    if (c != '\r') ++chunkLine_;
                    break;
                }
                if (chunkLine_ == 0) return complete(i);
                chunkLine_ = 0;
                break;
        }
    }
    chunkPos_ = i;
}

void RequestReceiver::hashBody(const char* data, std::size_t size) {
    if (size == 0) return;
    const auto start = std::chrono::steady_clock::now();
    bodyHash_.update({data, size});
    bodyHashMs_ += msSince(start);
}

void RequestReceiver::complete(std::size_t size) {
    requestSize_ = size;
    state_ = State::Complete;
    // A request without a body has no digest (and the hasher is still empty).
    if (headerSize_ < size) bodyDigest_ = bodyHash_.hex();
}

void RequestReceiver::fail(ReadRefusal why) {
    if (refusal_ == ReadRefusal::None) refusal_ = why;
    state_ = State::Refused;
    wantsContinue_ = false;
    releaseBody();
}

void RequestReceiver::refuse(ReadRefusal why) { fail(why); }

bool RequestReceiver::expire(Clock::time_point now) {
    if (state_ != State::Headers && state_ != State::Body) return false;
    if (!limiter_.expired(now)) return false;
    fail(ReadRefusal::Timeout);
    return true;
}

void RequestReceiver::releaseBody() {
    if (charged_ > 0) budget_.release(charged_);
    charged_ = 0;
}

void RequestReceiver::next(Clock::time_point now) {
    releaseBody();
    const std::size_t leftover = buffer_.size() - std::min(buffer_.size(), requestSize_);
    state_ = State::Waiting;
    refusal_ = ReadRefusal::None;
    headerSize_ = requestSize_ = 0;
    framing_ = Framing::None;
    wantsContinue_ = false;
    bodyDigest_.clear();
    bodyHashMs_ = 0.0;
    if (leftover == 0) {
        buffer_.clear();
        pool_.give(std::move(buffer_));
        buffer_ = ReceiveBuffer();
        return;
    }
    buffer_.dropFront(buffer_.size() - leftover);
    advance(0, now);
}

}  // namespace probe::server
