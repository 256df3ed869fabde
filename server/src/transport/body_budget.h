// Bytes of request bodies held in memory at once (received, or received and waiting for or
// being handled by a worker). A body is charged as its bytes arrive and released when its
// request is answered; a charge that does not fit is refused (the request gets 503 with
// Retry-After and its bytes are dropped: bodies never wait in memory for room). One body alone
// may take more than the budget, up to --max-upload-mb, so that a budget below that limit
// cannot refuse every large upload.
#pragma once

#include <cstdint>
#include <mutex>

namespace probe::server {

class BodyBudget {
  public:
    explicit BodyBudget(std::uint64_t limit) : limit_(limit) {}  // 0: unbounded

    // True when `bytes` more fit (then they are charged). `alreadyHeld` is what the asking
    // body holds: a body that holds everything in use may grow alone.
    bool tryCharge(std::uint64_t bytes, std::uint64_t alreadyHeld) {
        std::lock_guard lock(mutex_);
        if (limit_ != 0 && used_ + bytes > limit_ && used_ != alreadyHeld) return false;
        used_ += bytes;
        if (used_ > peak_) peak_ = used_;
        return true;
    }
    // Nothing more fits (a new body is refused at once).
    bool full() const {
        std::lock_guard lock(mutex_);
        return limit_ != 0 && used_ >= limit_;
    }
    void release(std::uint64_t bytes) {
        std::lock_guard lock(mutex_);
        used_ -= bytes;
    }
    std::uint64_t used() const {
        std::lock_guard lock(mutex_);
        return used_;
    }
    std::uint64_t peak() const {
        std::lock_guard lock(mutex_);
        return peak_;
    }
    std::uint64_t limit() const { return limit_; }

  private:
    const std::uint64_t limit_;
    mutable std::mutex mutex_;
    std::uint64_t used_ = 0, peak_ = 0;
};

}  // namespace probe::server
