#include "storage/cache.h"

#include <algorithm>
#include <stdexcept>

#include "storage/redis_store.h"

namespace probe::server {
namespace {

// The disk store's staged put as the store tier's.
class DiskStaged final : public StagedPut {
  public:
    DiskStaged(DiskStore& disk, DiskStore::Staged staged)
        : disk_(disk), staged_(std::move(staged)) {}
    bool commit() override { return disk_.commit(staged_); }
    DiskStore::Staged& staged() { return staged_; }

  private:
    DiskStore& disk_;
    DiskStore::Staged staged_;
};

// The embedded disk store as the cache's store tier.
class DiskTier final : public Store {
  public:
    explicit DiskTier(DiskStore& disk) : disk_(disk) {}
    std::optional<std::string> get(const std::string& key) override { return disk_.get(key); }
    bool put(const std::string& key, std::string_view payload) override {
        return disk_.put(key, payload);
    }
    void erase(const std::string& key) override { disk_.erase(key); }
    std::unique_ptr<StagedPut> stage(const std::string& key, std::string_view payload,
                                     const StageOptions& options) override {
        return std::make_unique<DiskStaged>(disk_, disk_.stage(key, payload, options));
    }
    std::vector<bool> commitAll(std::span<StagedPut* const> batch) override {
        std::vector<DiskStore::Staged*> files;
        for (StagedPut* put : batch) files.push_back(&static_cast<DiskStaged*>(put)->staged());
        return disk_.commitAll(files);
    }
    std::string_view backend() const override { return "disk"; }
    std::string location() const override { return disk_.dir().string(); }
    bool writable() const override { return disk_.writable(); }
    StoreStats stats() const override { return disk_.stats(); }
    void setStateListener(StateChanges::Listener listener) override {
        disk_.setStateListener(std::move(listener));
    }

  private:
    DiskStore& disk_;
};

bool isDisk(const std::string& backend) { return backend.empty() || backend == "disk"; }

}  // namespace

Cache::Cache(const CacheConfig& config)
    : memory_(config.memoryBytes),
      disk_(config.dir, isDisk(config.backend) ? config.diskBytes : 0) {
    if (isDisk(config.backend)) {
        store_ = std::make_unique<DiskTier>(disk_);
        return;
    }
    std::string error;
    auto url = parseRedisUrl(config.backend, &error);
    if (!url) throw std::invalid_argument("cache backend: " + error);
    RedisConfig redis;
    redis.url = *url;
    redis.ttlSeconds = config.ttlSeconds;
    store_ = std::make_unique<RedisStore>(std::move(redis));
    remote_ = true;
}

Bytes Cache::get(const std::string& key, CacheTier* tier) { return getChecked(key, {}, tier); }

Bytes Cache::getChecked(const std::string& key, const Check& valid, CacheTier* tier) {
    if (Bytes hit = memory_.get(key)) {
        ++memoryHits_;
        if (tier) *tier = CacheTier::Memory;
        return hit;
    }
    if (auto payload = store_->get(key)) {
        if (valid && !valid(*payload)) {
            store_->erase(key);
        } else {
            ++diskHits_;
            if (tier) *tier = remote_ ? CacheTier::Remote : CacheTier::Disk;
            auto value = std::make_shared<const std::string>(std::move(*payload));
            memory_.put(key, value);
            return value;
        }
    }
    ++misses_;
    if (tier) *tier = CacheTier::None;
    return nullptr;
}

bool Cache::put(const std::string& key, Bytes value) {
    if (!value) return false;
    memory_.put(key, value);
    return store_->put(key, *value);
}

// A store with nothing to do ahead: the put at commit().
class DeferredPut final : public StagedPut {
  public:
    DeferredPut(Store& store, std::string key, std::string_view payload)
        : store_(store), key_(std::move(key)), payload_(payload) {}
    bool commit() override { return store_.put(key_, payload_); }

  private:
    Store& store_;
    std::string key_;
    std::string_view payload_;
};

std::unique_ptr<StagedPut> Store::stage(const std::string& key, std::string_view payload,
                                        const StageOptions&) {
    return std::make_unique<DeferredPut>(*this, key, payload);
}

std::vector<bool> Store::commitAll(std::span<StagedPut* const> batch) {
    std::vector<bool> stored;
    for (StagedPut* put : batch) stored.push_back(put->commit());
    return stored;
}

Cache::Pending::Pending(Cache& cache, std::string key, std::string_view value, Tiers tiers,
                        Bytes shared, const StageOptions& options)
    : cache_(&cache),
      key_(std::move(key)),
      value_(value),
      shared_(std::move(shared)),
      tiers_(tiers),
      staged_(cache.store_->stage(key_, value_, options)) {}

void Cache::Pending::stored(bool inStore) {
    if (!inStore || tiers_ == Tiers::MemoryAndStore)
        cache_->memory_.put(key_, shared_ ? shared_ : std::make_shared<const std::string>(value_));
    cache_ = nullptr;
}

bool Cache::Pending::commit() {
    if (!cache_) return false;
    const bool inStore = staged_->commit();
    stored(inStore);
    return inStore;
}

Cache::Pending Cache::stage(std::string key, std::string_view value, Tiers tiers,
                            const StageOptions& options) {
    return Pending(*this, std::move(key), value, tiers, nullptr, options);
}

Cache::Pending Cache::stage(std::string key, Bytes value, Tiers tiers,
                            const StageOptions& options) {
    const std::string_view view = *value;
    return Pending(*this, std::move(key), view, tiers, std::move(value), options);
}

std::vector<bool> Cache::commitAll(std::span<Pending* const> batch) {
    std::vector<std::size_t> open;  // the places in `batch` of those not committed yet
    std::vector<StagedPut*> puts;
    for (std::size_t i = 0; i < batch.size(); ++i)
        if (batch[i]->cache_ == this) open.push_back(i), puts.push_back(batch[i]->staged_.get());
    const std::vector<bool> inStore = store_->commitAll(puts);
    std::vector<bool> stored(batch.size(), false);
    for (std::size_t k = 0; k < open.size(); ++k) {
        batch[open[k]]->stored(inStore[k]);
        stored[open[k]] = inStore[k];
    }
    return stored;
}

void Cache::erase(const std::string& key) {
    memory_.erase(key);
    store_->erase(key);
}

CacheStats Cache::stats() const {
    CacheStats s;
    s.memoryHits = memoryHits_;
    s.diskHits = diskHits_;
    s.misses = misses_;
    s.memoryBytes = memory_.bytes();
    s.memoryEntries = memory_.entries();
    s.memoryEvictions = memory_.evictions();
    s.disk = store_->stats();
    return s;
}

}  // namespace probe::server
