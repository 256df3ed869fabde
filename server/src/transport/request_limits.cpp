#include "transport/request_limits.h"

#include <algorithm>

namespace probe::server {

void RequestLimiter::beginRequest(Clock::time_point now) {
    inHeaders_ = true;
    headerBytes_ = lines_ = lineBytes_ = bodyReceived_ = 0;
    refusal_ = ReadRefusal::None;
    phaseStart_ = lastRead_ = now;
}

bool RequestLimiter::headerBytes(const char* data, std::uint64_t size, Clock::time_point now) {
    if (refusal_ != ReadRefusal::None) return false;
    lastRead_ = now;
    headerBytes_ += size;
    for (std::uint64_t i = 0; i < size; ++i) {
        ++lineBytes_;
        if (data[i] == '\n') {
            ++lines_;
            lineBytes_ = 0;
        } else if (lineBytes_ > kMaxLineBytes) {
            refusal_ = lines_ == 0 ? ReadRefusal::RequestLineTooLong : ReadRefusal::HeaderTooLarge;
            return false;
        }
    }
    if (headerBytes_ > limits_.maxHeaderBytes) refusal_ = ReadRefusal::HeaderTooLarge;
    return refusal_ == ReadRefusal::None;
}

void RequestLimiter::headersDone(Clock::time_point now) {
    inHeaders_ = false;
    phaseStart_ = lastRead_ = now;
    bodyReceived_ = 0;
}

void RequestLimiter::bodyBytes(std::uint64_t size, Clock::time_point now) {
    bodyReceived_ += size;
    lastRead_ = now;
}

RequestLimiter::Clock::time_point RequestLimiter::deadline() const {
    Clock::time_point phaseEnd;
    if (inHeaders_) {
        phaseEnd = phaseStart_ + limits_.headerTimeout;
    } else {
        // The grace, plus whole milliseconds for what arrived at the minimum rate.
        const std::uint64_t rate = std::max<std::uint64_t>(1, limits_.minBodyBytesPerSecond);
        const std::uint64_t earned =
            bodyReceived_ / rate * 1000 + (bodyReceived_ % rate) * 1000 / rate;
        phaseEnd = phaseStart_ + limits_.bodyGrace +
                   std::chrono::milliseconds(static_cast<std::int64_t>(earned));
    }
    return std::min(phaseEnd, lastRead_ + limits_.betweenReads);
}

bool RequestLimiter::expired(Clock::time_point now) {
    if (now <= deadline()) return false;
    refusal_ = ReadRefusal::Timeout;
    return true;
}

}  // namespace probe::server
