// The two-tier cache of the service: an in-memory LRU in front of a store (store.h): the
// on-disk store by default, or Redis shared by several replicas (`backend` redis://...). Both
// are keyed by strings the service builds from SHA-256 ids and canonical parameters; values are
// immutable bytes. Writes go to both tiers; a store hit is promoted into memory.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/disk_store.h"
#include "storage/memory_lru.h"
#include "storage/store.h"

namespace probe::server {

struct CacheConfig {
    std::filesystem::path dir;
    std::uint64_t memoryBytes = 0;
    std::uint64_t diskBytes = 0;
    // "disk" (or empty): DiskStore under `dir`. "redis://HOST:PORT[/DB]": RedisStore, entries
    // living `ttlSeconds` after their last read (0: forever); the disk store is then disabled.
    std::string backend = "disk";
    std::uint64_t ttlSeconds = 7 * 24 * 3600;
};

// Disk: found in the store tier, whichever it is (disk or redis); Remote: in a remote store.
enum class CacheTier { Memory, Disk, None, Remote };

struct CacheStats {
    std::uint64_t memoryHits = 0, diskHits = 0, misses = 0;
    std::uint64_t memoryBytes = 0, memoryEntries = 0, memoryEvictions = 0;
    StoreStats disk;  // the store tier's, whichever it is (errors: failed remote round trips)
};

class Cache {
  public:
    // Throws std::invalid_argument for a backend it does not know.
    explicit Cache(const CacheConfig& config);

    // nullptr on a miss. `tier` (optional) tells where it was found.
    Bytes get(const std::string& key, CacheTier* tier = nullptr);
    // The same, a value of the store tier checked by `valid` before it is promoted into memory
    // (one it refuses is erased from the store and is a miss). A memory hit is not checked
    // again: for a key always read this way (an image against its id) the memory tier holds
    // only values that passed, or that this process stored itself.
    using Check = std::function<bool(std::string_view value)>;
    Bytes getChecked(const std::string& key, const Check& valid, CacheTier* tier = nullptr);
    // Stores in memory and on disk; false when the disk write failed (memory still has it).
    // For values that can be computed again (results, previews: DiskStore::put).
    bool put(const std::string& key, Bytes value);

    // Which tiers a staged value goes to: both (as put()), or the store only (large values read
    // rarely, such as an upload's image: no copy of them in the memory LRU), into memory as
    // well only when the store did not take it (failing or disabled), so that this process
    // still has it.
    enum class Tiers { MemoryAndStore, StoreOnly };
    // put() in two steps (Store::stage): written ahead into the store tier, stored by commit()
    // (false: not stored in the store tier, as put()); dropped if never committed. `value`
    // must outlive it (it is stored from where it is), or be given as Bytes (kept with it,
    // and what the memory LRU then holds).
    class Pending {
      public:
        Pending(Pending&&) noexcept = default;
        Pending& operator=(Pending&&) noexcept = default;
        bool commit();

      private:
        friend class Cache;
        Pending(Cache& cache, std::string key, std::string_view value, Tiers tiers, Bytes shared,
                const StageOptions& options);
        void stored(bool inStore);  // into memory as `tiers` says; committed from then on
        Cache* cache_;              // null once committed
        std::string key_;
        std::string_view value_;
        Bytes shared_;  // null: value_ is the caller's
        Tiers tiers_;
        std::unique_ptr<StagedPut> staged_;
    };
    // `options`: what the caller knows of the value (Store::stage).
    Pending stage(std::string key, std::string_view value, Tiers tiers,
                  const StageOptions& options = {});
    Pending stage(std::string key, Bytes value, Tiers tiers, const StageOptions& options = {});
    // Pending puts of this cache stored as one step, in their order (Store::commitAll: the disk
    // store makes their files durable together); whether each was stored, as commit(). One
    // committed before is skipped (false).
    std::vector<bool> commitAll(std::span<Pending* const> batch);
    void erase(const std::string& key);

    bool writable() const { return store_->writable(); }
    // Whether the store tier answers (a remote store pings; see Store::reachable).
    bool reachable() { return store_->reachable(); }
    CacheStats stats() const;  // `disk`: the store tier's figures, whichever it is
    const std::filesystem::path& dir() const { return disk_.dir(); }
    DiskStore& disk() { return disk_; }  // disabled (capacity 0) with a remote store
    Store& store() { return *store_; }
    bool remote() const { return remote_; }
    MemoryLru& memory() { return memory_; }

  private:
    MemoryLru memory_;
    DiskStore disk_;
    std::unique_ptr<Store> store_;  // the disk store (through an adapter) or a remote one
    bool remote_ = false;
    std::atomic<std::uint64_t> memoryHits_{0}, diskHits_{0}, misses_{0};
};

}  // namespace probe::server
