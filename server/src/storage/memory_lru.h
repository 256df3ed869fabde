// In-memory LRU of immutable byte strings, bounded by the bytes of its keys and values.
// Thread-safe. Values are shared, never copied on a hit.
#pragma once

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

namespace probe::server {

using Bytes = std::shared_ptr<const std::string>;

class MemoryLru {
public:
    explicit MemoryLru(std::uint64_t capacityBytes) : capacity_(capacityBytes) {}

    Bytes get(const std::string& key);  // nullptr on a miss; a hit becomes the newest
    // Inserts or replaces; evicts least recently used entries to fit. A value larger than the
    // whole capacity is not kept.
    void put(const std::string& key, Bytes value);
    void erase(const std::string& key);

    std::uint64_t bytes() const;
    std::uint64_t entries() const;
    std::uint64_t evictions() const;
    std::uint64_t capacity() const { return capacity_; }

private:
    struct Entry {
        std::string key;
        Bytes value;
    };
    static std::uint64_t cost(const Entry& e) { return e.key.size() + e.value->size(); }
    void eraseLocked(std::list<Entry>::iterator it);

    const std::uint64_t capacity_;
    mutable std::mutex mutex_;
    std::list<Entry> order_;  // front: most recently used
    std::unordered_map<std::string, std::list<Entry>::iterator> index_;
    std::uint64_t bytes_ = 0;
    std::uint64_t evictions_ = 0;
};

}  // namespace probe::server
