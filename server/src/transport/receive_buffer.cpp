#include "transport/receive_buffer.h"

#include <algorithm>
#include <cstring>

namespace probe::server {

void ReceiveBuffer::reserve(std::size_t capacity) {
    if (capacity <= capacity_) return;
    // new char[] default-initialises: no zero fill, the pages are touched only by recv().
    std::unique_ptr<char[]> grown(new char[capacity]);
    if (size_ > 0) std::memcpy(grown.get(), data_.get(), size_);
    data_ = std::move(grown);
    capacity_ = capacity;
}

void ReceiveBuffer::dropFront(std::size_t n) {
    n = std::min(n, size_);
    if (n < size_) std::memmove(data_.get(), data_.get() + n, size_ - n);
    size_ -= n;
}

ReceiveBuffer BufferPool::take(std::size_t capacity) {
    ReceiveBuffer out;
    if (capacity >= min_) {
        std::lock_guard lock(mutex_);
        auto best = free_.end();
        for (auto it = free_.begin(); it != free_.end(); ++it)
            if (it->capacity() >= capacity &&
                (best == free_.end() || it->capacity() < best->capacity()))
                best = it;
        if (best != free_.end()) {
            bytes_ -= best->capacity();
            out = std::move(*best);
            free_.erase(best);
        }
    }
    out.reserve(capacity);
    return out;
}

void BufferPool::give(ReceiveBuffer buffer) {
    if (buffer.capacity() < min_ || buffer.capacity() > max_) return;
    buffer.clear();
    std::lock_guard lock(mutex_);
    // Full: the smallest blocks make room for a larger one, never the other way round.
    std::sort(free_.begin(), free_.end(), [](const ReceiveBuffer& a, const ReceiveBuffer& b) {
        return a.capacity() < b.capacity();
    });
    while (!free_.empty() && bytes_ + buffer.capacity() > max_ &&
           free_.front().capacity() < buffer.capacity()) {
        bytes_ -= free_.front().capacity();
        free_.erase(free_.begin());
    }
    if (bytes_ + buffer.capacity() > max_) return;
    bytes_ += buffer.capacity();
    free_.push_back(std::move(buffer));
}

std::size_t BufferPool::pooledBytes() const {
    std::lock_guard lock(mutex_);
    return bytes_;
}

}  // namespace probe::server
