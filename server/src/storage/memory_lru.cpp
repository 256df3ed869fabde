#include "storage/memory_lru.h"

namespace probe::server {

Bytes MemoryLru::get(const std::string& key) {
    std::lock_guard lock(mutex_);
    auto found = index_.find(key);
    if (found == index_.end()) return nullptr;
    order_.splice(order_.begin(), order_, found->second);
    return found->second->value;
}

void MemoryLru::put(const std::string& key, Bytes value) {
    if (!value) return;
    std::lock_guard lock(mutex_);
    if (auto found = index_.find(key); found != index_.end()) eraseLocked(found->second);
    Entry entry{key, std::move(value)};
    const std::uint64_t c = cost(entry);
    if (c > capacity_) return;
    while (bytes_ + c > capacity_ && !order_.empty()) {
        eraseLocked(std::prev(order_.end()));
        ++evictions_;
    }
    order_.push_front(std::move(entry));
    index_.emplace(key, order_.begin());
    bytes_ += c;
}

void MemoryLru::erase(const std::string& key) {
    std::lock_guard lock(mutex_);
    if (auto found = index_.find(key); found != index_.end()) eraseLocked(found->second);
}

void MemoryLru::eraseLocked(std::list<Entry>::iterator it) {
    bytes_ -= cost(*it);
    index_.erase(it->key);
    order_.erase(it);
}

std::uint64_t MemoryLru::bytes() const {
    std::lock_guard lock(mutex_);
    return bytes_;
}

std::uint64_t MemoryLru::entries() const {
    std::lock_guard lock(mutex_);
    return index_.size();
}

std::uint64_t MemoryLru::evictions() const {
    std::lock_guard lock(mutex_);
    return evictions_;
}

}  // namespace probe::server
