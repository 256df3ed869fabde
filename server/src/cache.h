// The two-tier cache of the service: an in-memory LRU in front of the on-disk store. Both are
// keyed by strings the service builds from SHA-256 ids and canonical parameters; values are
// immutable bytes. Writes go to both tiers; a disk hit is promoted into memory.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <string>

#include "disk_store.h"
#include "memory_lru.h"

namespace probe::server {

struct CacheConfig {
    std::filesystem::path dir;
    std::uint64_t memoryBytes = 0;
    std::uint64_t diskBytes = 0;
};

enum class CacheTier { Memory, Disk, None };

struct CacheStats {
    std::uint64_t memoryHits = 0, diskHits = 0, misses = 0;
    std::uint64_t memoryBytes = 0, memoryEntries = 0, memoryEvictions = 0;
    DiskStoreStats disk;
};

class Cache {
public:
    explicit Cache(const CacheConfig& config);

    // nullptr on a miss. `tier` (optional) tells where it was found.
    Bytes get(const std::string& key, CacheTier* tier = nullptr);
    // Stores in memory and on disk; false when the disk write failed (memory still has it).
    bool put(const std::string& key, Bytes value);
    void erase(const std::string& key);

    bool writable() const { return disk_.writable(); }
    CacheStats stats() const;
    const std::filesystem::path& dir() const { return disk_.dir(); }
    DiskStore& disk() { return disk_; }
    MemoryLru& memory() { return memory_; }

private:
    MemoryLru memory_;
    DiskStore disk_;
    std::atomic<std::uint64_t> memoryHits_{0}, diskHits_{0}, misses_{0};
};

}  // namespace probe::server
