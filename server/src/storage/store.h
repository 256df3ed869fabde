// The storage tier behind the memory LRU (cache.h): a byte store keyed by the service's cache
// keys. Two implementations: the embedded on-disk store (DiskStore, the default, one replica)
// and RedisStore (several replicas sharing one cache). Implementations are thread-safe, never
// throw for IO, and never return a value whose checksum does not match (it is dropped and
// counted as corrupt instead).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/state_changes.h"

namespace probe::server {

struct StoreStats {
    std::uint64_t entries = 0;  // what the store knows of (0 where it does not count)
    std::uint64_t bytes = 0;
    std::uint64_t evictions = 0;
    std::uint64_t corrupt = 0;  // values found damaged and dropped
    std::uint64_t writeFailures = 0;
    std::uint64_t errors = 0;    // failed round trips (unreachable, timeouts, error replies)
    std::string lastWriteError;  // why the standing write failure failed ("" if none)
};

// What the caller of Store::stage knows of a value.
struct StageOptions {
    // Its SHA-256 in hex where the caller has it (an upload's id; the disk store's checksum),
    // else empty.
    std::string_view sha256;
    // It can be computed again (a result, a preview): the disk store then renames it before
    // it is durable and fsyncs it after, so that one journal commit carries it with its batch's
    // renames. A crash between the two can leave it in place incomplete, which its checksum
    // drops as a miss. Otherwise a value is durable before it is visible.
    bool recomputable = false;
};

// A put written ahead (Store::stage): commit() stores it, with put()'s result; one that is
// destroyed uncommitted leaves nothing behind.
class StagedPut {
  public:
    virtual ~StagedPut() = default;
    virtual bool commit() = 0;
};

class Store {
  public:
    virtual ~Store() = default;

    virtual std::optional<std::string> get(const std::string& key) = 0;
    virtual bool put(const std::string& key, std::string_view payload) = 0;  // false: not stored
    virtual void erase(const std::string& key) = 0;
    // put() in two steps, for a value known before it may be stored: what can be done ahead
    // (the disk store writes and fsyncs its temp file) is done here, the entry appears at
    // commit(). `payload` must outlive the StagedPut. By default nothing is done ahead.
    virtual std::unique_ptr<StagedPut> stage(const std::string& key, std::string_view payload,
                                             const StageOptions& options);
    // Puts staged by this store, stored as one step in their order (the disk store makes them
    // durable together); whether each was stored. By default each commit() in turn.
    virtual std::vector<bool> commitAll(std::span<StagedPut* const> batch);

    virtual std::string_view backend() const = 0;  // "disk", "redis"
    virtual std::string location() const = 0;      // a folder, or redis://host:port/db
    // Whether the store answers now. May do a round trip (a remote store pings, unless it is
    // waiting out a reconnection backoff); a local store is always reachable.
    virtual bool reachable() { return true; }
    virtual bool writable() const = 0;
    virtual StoreStats stats() const = 0;
    // Told once per change of the store's health: writes failing or working again (disk), the
    // server unreachable or reachable again (remote).
    virtual void setStateListener(StateChanges::Listener listener) = 0;
};

}  // namespace probe::server
