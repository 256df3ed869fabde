// Row blocks over threads with pooled scratch (row_blocks.h).
#include "row_blocks.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

namespace probe::detail {

namespace {

// Scratch kept between requests: a few buffers of up to 8 MiB each (a 32-row block of RGB
// floats is 384 KiB at 1k wide, 6 MiB at 16k; the sun's luminance plane of a 2k probe is
// 8 MiB); larger ones are freed after use. At most 64 MiB stay allocated.
constexpr std::size_t kPoolKeep = 8;
constexpr std::size_t kPoolMaxBytes = std::size_t(8) << 20;

class ScratchPool {
  public:
    // The smallest buffer that holds `floats` (none: the largest, which then grows), so that
    // a request's buffers of different sizes find their like again and fault in no new pages.
    std::unique_ptr<RowScratch> take(std::size_t floats) {
        std::lock_guard lock(mutex_);
        if (free_.empty()) return std::make_unique<RowScratch>();
        std::size_t best = 0;
        for (std::size_t i = 1; i < free_.size(); ++i) {
            const std::size_t c = free_[i]->capacity(), b = free_[best]->capacity();
            const bool fits = c >= floats, bestFits = b >= floats;
            if ((fits && (!bestFits || c < b)) || (!fits && !bestFits && c > b)) best = i;
        }
        auto s = std::move(free_[best]);
        free_.erase(free_.begin() + std::ptrdiff_t(best));
        return s;
    }
    void give(std::unique_ptr<RowScratch> s) {
        if (s->capacity() * sizeof(float) + s->bytes.capacity() +
                s->counts.capacity() * sizeof(std::uint32_t) >
            kPoolMaxBytes)
            return;
        std::lock_guard lock(mutex_);
        if (free_.size() < kPoolKeep) free_.push_back(std::move(s));
    }

  private:
    std::mutex mutex_;
    std::vector<std::unique_ptr<RowScratch>> free_;
};

ScratchPool& pool() {
    static ScratchPool p;
    return p;
}

}  // namespace

float* RowScratch::rows(std::size_t floats) {
    if (capacity_ < floats) {
        rows_.reset(new float[floats]);  // not value-initialised: no zero-fill
        capacity_ = floats;
    }
    return rows_.get();
}

PooledScratch::PooledScratch(std::size_t floats) : scratch_(pool().take(floats)) {}
PooledScratch::~PooledScratch() {
    if (scratch_) pool().give(std::move(scratch_));
}
PooledScratch::PooledScratch(PooledScratch&&) noexcept = default;
PooledScratch& PooledScratch::operator=(PooledScratch&& other) noexcept {
    if (this != &other) {
        if (scratch_) pool().give(std::move(scratch_));
        scratch_ = std::move(other.scratch_);
    }
    return *this;
}

int hardwareThreads() {
    static const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    return threads;
}

int blockThreads(int requested, int blocks) {
    int threads = requested > 0 ? requested : hardwareThreads();
    return std::max(1, std::min(threads, blocks));
}

void forEachBlock(int blocks, int threads,
                  const std::function<void(int block, int worker, RowScratch&)>& work) {
    std::atomic<int> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex errorMutex;
    auto worker = [&](int index) {
        std::unique_ptr<RowScratch> scratch = pool().take(0);
        try {
            for (int b = next++; b < blocks && !failed; b = next++) work(b, index, *scratch);
        } catch (...) {
            std::lock_guard lock(errorMutex);
            if (!error) error = std::current_exception();
            failed = true;
        }
        pool().give(std::move(scratch));
    };
    std::vector<std::thread> helpers;
    for (int t = 1; t < threads; ++t) helpers.emplace_back(worker, t);
    worker(0);
    for (auto& t : helpers) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace probe::detail
