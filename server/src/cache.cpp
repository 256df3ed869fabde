#include "cache.h"

namespace probe::server {

Cache::Cache(const CacheConfig& config)
    : memory_(config.memoryBytes), disk_(config.dir, config.diskBytes) {}

Bytes Cache::get(const std::string& key, CacheTier* tier) {
    if (Bytes hit = memory_.get(key)) {
        ++memoryHits_;
        if (tier) *tier = CacheTier::Memory;
        return hit;
    }
    if (auto payload = disk_.get(key)) {
        ++diskHits_;
        if (tier) *tier = CacheTier::Disk;
        auto value = std::make_shared<const std::string>(std::move(*payload));
        memory_.put(key, value);
        return value;
    }
    ++misses_;
    if (tier) *tier = CacheTier::None;
    return nullptr;
}

bool Cache::put(const std::string& key, Bytes value) {
    if (!value) return false;
    memory_.put(key, value);
    return disk_.put(key, *value);
}

void Cache::erase(const std::string& key) {
    memory_.erase(key);
    disk_.erase(key);
}

CacheStats Cache::stats() const {
    CacheStats s;
    s.memoryHits = memoryHits_;
    s.diskHits = diskHits_;
    s.misses = misses_;
    s.memoryBytes = memory_.bytes();
    s.memoryEntries = memory_.entries();
    s.memoryEvictions = memory_.evictions();
    s.disk = disk_.stats();
    return s;
}

}  // namespace probe::server
