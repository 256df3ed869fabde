#include "transport/request_receiver.h"
#include "probe/elapsed.h"
#include "transport/message_syntax.h"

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
        headLines_ = 0;
        minorVersion_ = 1;
        frontChecked_ = false;
    }
    if (state_ == State::Headers) scanHeaders(from, now);
    if (state_ == State::Body) bodyArrived(std::max(from, headerSize_), now);
}

void RequestReceiver::scanHeaders(std::size_t from, Clock::time_point now) {
    if (!frontChecked_) {
        std::size_t dropped = 0;
        if (!skipLeadingEmptyLine(dropped)) return;
        from = from >= dropped ? from - dropped : 0;  // the new bytes moved to the front
    }
    const char* data = buffer_.data();
    std::size_t counted = from;  // bytes handed to the limiter so far
    for (std::size_t i = from; i < buffer_.size(); ++i) {
        if (data[i] != '\n') continue;
        if (!limiter_.headerBytes(data + counted, i + 1 - counted, now))
            return fail(limiter_.refusal());
        counted = i + 1;
        std::string_view line(data + lineStart_, i - lineStart_);  // without the '\n'
        // Lines end in CRLF: a bare LF is refused, as httplib (which parses the head after
        // us) would read it otherwise.
        if (line.empty() || line.back() != '\r') return fail(ReadRefusal::Malformed);
        line.remove_suffix(1);
        lineStart_ = i + 1;
        if (line.empty() && headLines_ > 0) {  // the blank line: the header block ends here
            headerSize_ = i + 1;
            return headersEnded(now);
        }
        if (const ReadRefusal bad = checkHeadLine(line); bad != ReadRefusal::None)
            return fail(bad);
    }
    if (!limiter_.headerBytes(data + counted, buffer_.size() - counted, now))
        fail(limiter_.refusal());
}

bool RequestReceiver::skipLeadingEmptyLine(std::size_t& dropped) {
    // RFC 9112 2.2: one empty line before the request line is ignored (a client that ended
    // the previous body with an extra CRLF). A lone CR waits for what follows it.
    const std::string_view front(buffer_.data(), buffer_.size());
    if (front == "\r") return false;
    frontChecked_ = true;
    dropped = front.starts_with("\r\n") ? 2 : 0;
    if (dropped > 0) buffer_.dropFront(dropped);
    return true;
}

ReadRefusal RequestReceiver::checkHeadLine(std::string_view line) {
    if (headLines_++ == 0) {
        const RequestLine requestLine = parseRequestLine(line);
        minorVersion_ = requestLine.minorVersion;
        return requestLine.refusal;
    }
    std::string_view name, value;
    return parseFieldLine(line, name, value) ? ReadRefusal::None : ReadRefusal::Malformed;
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
    chunkDigits_ = chunkExtension_ = chunkSpace_ = chunkCR_ = false;
    trailerLineStart_ = headerSize_;
}

bool RequestReceiver::parseFraming() {
    framing_ = Framing::None;
    contentLength_ = 0;
    wantsContinue_ = false;
    forwardedFor_.clear();
    closeOption_ = false;
    bool haveLength = false;
    int hosts = 0;
    TransferCodings codings;
    const std::string_view block(buffer_.data(), headerSize_);
    std::size_t pos = block.find('\n');  // past the request line
    while (pos != std::string_view::npos && pos + 1 < block.size()) {
        const std::size_t start = pos + 1;
        pos = block.find('\n', start);
        std::string_view line =
            block.substr(start, (pos == std::string_view::npos ? block.size() : pos) - start);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        std::string_view name, value;
        if (!parseFieldLine(line, name, value)) continue;  // the blank line (checked as it came)
        if (equalsIgnoreCase(name, "Content-Length")) {
            // 1*DIGIT; a second line with another value is an error (RFC 9112 6.3).
            std::uint64_t n = 0;
            auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
            if (ec != std::errc() || end != value.data() + value.size() || value.empty() ||
                (haveLength && n != contentLength_))
                return refuseFraming(ReadRefusal::Malformed);
            haveLength = true;
            contentLength_ = n;
        } else if (equalsIgnoreCase(name, "Transfer-Encoding")) {
            codings.add(value);
        } else if (equalsIgnoreCase(name, "Host")) {
            if (++hosts > 1 || !validHost(value)) return refuseFraming(ReadRefusal::Malformed);
        } else if (equalsIgnoreCase(name, "Connection")) {
            noteConnectionOptions(value);
        } else if (equalsIgnoreCase(name, "Expect")) {
            wantsContinue_ = equalsIgnoreCase(value, "100-continue");
        } else if (equalsIgnoreCase(name, "X-Forwarded-For")) {
            forwardedFor_ = std::string(lastElement(value));
        }
    }
    // An HTTP/1.1 request names its Host (RFC 9112 3.2).
    if (minorVersion_ >= 1 && hosts == 0) return refuseFraming(ReadRefusal::Malformed);
    if (codings.present()) {
        // Both framings (a proxy may read the other one), or Transfer-Encoding in HTTP/1.0:
        // the request's end is in doubt (RFC 9112 6.1, 6.3).
        if (haveLength || minorVersion_ == 0) return refuseFraming(ReadRefusal::Malformed);
        if (const ReadRefusal bad = codings.verdict(); bad != ReadRefusal::None)
            return refuseFraming(bad);
    }
    framing_ = codings.present() ? Framing::Chunked : haveLength ? Framing::Length : Framing::None;
    return true;
}

void RequestReceiver::noteConnectionOptions(std::string_view value) {
    std::size_t pos = 0;
    while (pos <= value.size()) {
        const std::size_t comma = std::min(value.find(',', pos), value.size());
        const std::string_view option = trim(value.substr(pos, comma - pos));
        pos = comma + 1;
        if (equalsIgnoreCase(option, "close")) closeOption_ = true;
    }
}

bool RequestReceiver::refuseFraming(ReadRefusal why) {
    fail(why);
    return false;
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
            case Chunk::Size:  // chunk-size [BWS ";" chunk-ext] CRLF (RFC 9112 7.1)
                ++i;
                if (++chunkLine_ > kMaxChunkLine) return fail(ReadRefusal::Malformed);
                if (chunkCR_ && c != '\n') return fail(ReadRefusal::Malformed);  // a bare CR
                if (c == '\n') {
                    if (!chunkDigits_ || !chunkCR_) return fail(ReadRefusal::Malformed);
                    if (chunkData_ + chunkLeft_ > limits_.maxBodyBytes)
                        return fail(ReadRefusal::BodyTooLarge);
                    chunk_ = chunkLeft_ == 0 ? Chunk::Trailer : Chunk::Data;
                    chunkLine_ = 0;
                    chunkDigits_ = chunkExtension_ = chunkSpace_ = chunkCR_ = false;
                    trailerLineStart_ = i;
                } else if (c == '\r') {
                    chunkCR_ = true;
                } else if (chunkExtension_) {
                    if (c != '\t' && (static_cast<unsigned char>(c) < 0x20 || c == 0x7f))
                        return fail(ReadRefusal::Malformed);
                } else if (!chunkDigits_) {  // the size comes first: no space, sign or "0x"
                    const int d = hexDigit(c);
                    if (d < 0) return fail(ReadRefusal::Malformed);
                    chunkLeft_ = std::uint64_t(d);
                    chunkDigits_ = true;
                } else if (c == ';') {
                    chunkExtension_ = true;
                } else if (c == ' ' || c == '\t') {
                    chunkSpace_ = true;  // BWS before a ';'
                } else {
                    const int d = hexDigit(c);
                    if (d < 0 || chunkSpace_) return fail(ReadRefusal::Malformed);
                    if (chunkLeft_ > (limits_.maxBodyBytes >> 4))
                        return fail(ReadRefusal::BodyTooLarge);
                    chunkLeft_ = chunkLeft_ * 16 + std::uint64_t(d);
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
            case Chunk::DataEnd:  // the CRLF after a chunk's data, nothing else
                ++i;
                if (c == '\n' && chunkCR_) {
                    chunk_ = Chunk::Size;
                    chunkCR_ = false;
                } else if (c == '\r' && !chunkCR_) {
                    chunkCR_ = true;
                } else {
                    return fail(ReadRefusal::Malformed);
                }
                break;
            case Chunk::Trailer: {  // field lines, then a blank line
                ++i;
                if (++trailerBytes_ > limits_.maxHeaderBytes)
                    return fail(ReadRefusal::HeaderTooLarge);
                if (c != '\n') break;
                std::string_view line(data + trailerLineStart_, i - 1 - trailerLineStart_);
                if (line.empty() || line.back() != '\r') return fail(ReadRefusal::Malformed);
                line.remove_suffix(1);
                trailerLineStart_ = i;
                if (line.empty()) return complete(i);
                std::string_view name, value;
                if (!parseFieldLine(line, name, value)) return fail(ReadRefusal::Malformed);
                break;
            }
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
