// The bytes of one request as they arrive: one block, grown only when needed (a body with a
// Content-Length gets its whole size reserved once, at the end of the headers), never
// zero-filled, since every byte is written by recv() before it is read. Large blocks go back
// to a bounded pool when their request is answered, so that the next large upload (on any
// connection) writes into pages that are already mapped instead of faulting in fresh ones.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace probe::server {

class ReceiveBuffer {
  public:
    ReceiveBuffer() = default;
    // A moved-from buffer is empty, with no block.
    ReceiveBuffer(ReceiveBuffer&& o) noexcept
        : data_(std::move(o.data_)), capacity_(o.capacity_), size_(o.size_) {
        o.capacity_ = o.size_ = 0;
    }
    ReceiveBuffer& operator=(ReceiveBuffer&& o) noexcept {
        data_ = std::move(o.data_);
        capacity_ = o.capacity_;
        size_ = o.size_;
        o.capacity_ = o.size_ = 0;
        return *this;
    }

    char* data() { return data_.get(); }
    const char* data() const { return data_.get(); }
    std::size_t size() const { return size_; }
    std::size_t capacity() const { return capacity_; }
    std::size_t room() const { return capacity_ - size_; }
    char* end() { return data_.get() + size_; }

    // At least `capacity` bytes in all, the content kept.
    void reserve(std::size_t capacity);
    // `n` bytes were written at end().
    void commit(std::size_t n) { size_ += n; }
    // Drops the first `n` bytes (the rest, a pipelined next request, moves to the front).
    void dropFront(std::size_t n);
    void clear() { size_ = 0; }

  private:
    std::unique_ptr<char[]> data_;
    std::size_t capacity_ = 0;
    std::size_t size_ = 0;
};

// Emptied blocks kept for reuse: at most maxBytes in all, each of at least minBytes (small
// blocks are cheap to allocate) and at most maxBytes.
class BufferPool {
  public:
    BufferPool(std::size_t minBytes, std::size_t maxBytes) : min_(minBytes), max_(maxBytes) {}

    // A block of at least `capacity` bytes: a pooled one that fits (the smallest), else new.
    ReceiveBuffer take(std::size_t capacity);
    // Keeps `buffer` (emptied) if it is worth keeping and fits; else frees it.
    void give(ReceiveBuffer buffer);
    std::size_t pooledBytes() const;

  private:
    const std::size_t min_, max_;
    mutable std::mutex mutex_;
    std::vector<ReceiveBuffer> free_;
    std::size_t bytes_ = 0;
};

}  // namespace probe::server
