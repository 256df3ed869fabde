// Internal to core: a decoder's row blocks spread over threads, each thread with scratch
// buffers taken from a small process-wide pool (bounded in count and size), so that requests
// reuse warm memory instead of faulting in and zero-filling fresh buffers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace probe::detail {

// One thread's buffers. rows() is uninitialised memory: the decoder overwrites it whole.
class RowScratch {
  public:
    float* rows(std::size_t floats);
    std::vector<std::uint8_t> bytes;    // a decoder's own scratch (Radiance: channel planes)
    std::vector<std::uint32_t> counts;  // a histogram's (the sun's luminance scan)
    std::size_t capacity() const { return capacity_; }

  private:
    std::unique_ptr<float[]> rows_;
    std::size_t capacity_ = 0;
};

// A scratch of the same pool held beyond one block (a pass's luminance plane, rows read again),
// given back when it goes.
class PooledScratch {
  public:
    // One that holds `floats` rows floats without growing, when the pool has one.
    explicit PooledScratch(std::size_t floats = 0);
    ~PooledScratch();
    PooledScratch(PooledScratch&&) noexcept;
    PooledScratch& operator=(PooledScratch&&) noexcept;
    RowScratch& operator*() { return *scratch_; }
    RowScratch* operator->() { return scratch_.get(); }

  private:
    std::unique_ptr<RowScratch> scratch_;
};

// The machine's hardware threads (at least 1), read once: std::thread::hardware_concurrency
// opens and reads a file in /sys on every call, ~10 us, more than a tiny probe's projection.
int hardwareThreads();

// Threads for `blocks` blocks: `requested` (0: one per hardware thread), at most `blocks`.
int blockThreads(int requested, int blocks);

// work(block, worker, scratch) for block = 0 .. blocks - 1, on `threads` threads (the caller's
// among them, worker 0; the others 1 .. threads - 1), blocks taken in increasing order. The
// first exception thrown is rethrown here after every thread has stopped.
void forEachBlock(int blocks, int threads,
                  const std::function<void(int block, int worker, RowScratch&)>& work);

}  // namespace probe::detail
