#include "transport/request_limits.h"

#include <algorithm>

namespace probe::server {

void RequestLimiter::beginRequest(Clock::time_point now) {
    inHeaders_ = true;
    headerBytes_ = lines_ = lineBytes_ = 0;
    refusal_ = ReadRefusal::None;
    deadline_ = now + limits_.headerTimeout;
}

void RequestLimiter::headersDone(Clock::time_point now,
                                 std::optional<std::uint64_t> contentLength) {
    inHeaders_ = false;
    const std::uint64_t bytes = contentLength.value_or(limits_.maxBodyBytes);
    const std::uint64_t rate = std::max<std::uint64_t>(1, limits_.minBodyBytesPerSecond);
    // Whole milliseconds, capped at a year so that the sum cannot overflow the clock.
    const std::uint64_t ms = std::min<std::uint64_t>(
        bytes / rate * 1000 + (bytes % rate) * 1000 / rate, std::uint64_t(365) * 24 * 3600 * 1000);
    deadline_ = now + limits_.headerTimeout + std::chrono::milliseconds(ms);
}

bool RequestLimiter::mayRead() {
    if (!inHeaders_ || refusal_ != ReadRefusal::None) return refusal_ == ReadRefusal::None;
    if (lineBytes_ > kMaxLineBytes)
        refusal_ = lines_ == 0 ? ReadRefusal::RequestLineTooLong : ReadRefusal::HeaderTooLarge;
    else if (headerBytes_ > limits_.maxHeaderBytes)
        refusal_ = ReadRefusal::HeaderTooLarge;
    return refusal_ == ReadRefusal::None;
}

void RequestLimiter::consumed(const char* data, std::uint64_t size) {
    if (!inHeaders_) return;
    headerBytes_ += size;
    for (std::uint64_t i = 0; i < size; ++i) {
        ++lineBytes_;
        if (data[i] == '\n') {
            ++lines_;
            lineBytes_ = 0;
        }
    }
}

}  // namespace probe::server
