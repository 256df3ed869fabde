// The cache's storage tier in Redis (hiredis), shared by every replica that names the same
// server: `--cache redis://HOST:PORT`. Each value is the disk store's checksummed record
// (DiskStore::encode: magic, SHA-256 of key and payload, lengths, key, payload) under the key
// PREFIX + key, written with SET .. EX ttl and read with GETEX .. EX ttl (so entries read
// within the TTL stay); a record that does not verify is deleted and reported as a miss.
//
// Connections come from a small pool (one per concurrent caller, at most `maxIdle` kept), each
// with a connect and a command timeout. When Redis cannot be reached every call fails fast
// (gets miss, puts answer false) and `reachable()` is false; a new connection is tried after a
// backoff that doubles from `backoffMin` to `backoffMax`, on the next call or health check, and
// the first that succeeds makes the store reachable again.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storage/store.h"

struct redisContext;
struct redisReply;

namespace probe::server {

struct RedisUrl {
    std::string host;
    int port = 6379;
    int db = 0;
    std::string password;  // from redis://:PASSWORD@host (AUTH)
};

// redis://HOST[:PORT][/DB], or redis://:PASSWORD@HOST[:PORT][/DB]. nullopt (and `error` set,
// when given) for anything else.
std::optional<RedisUrl> parseRedisUrl(std::string_view url, std::string* error = nullptr);
std::string toString(const RedisUrl& url);  // without the password

struct RedisConfig {
    RedisUrl url;
    std::uint64_t ttlSeconds = 7 * 24 * 3600;  // 0: entries never expire
    std::string prefix = "probe:";
    std::chrono::milliseconds connectTimeout{500};
    std::chrono::milliseconds commandTimeout{1000};
    std::chrono::milliseconds backoffMin{100};
    std::chrono::milliseconds backoffMax{2000};
    std::size_t maxIdle = 8;
};

class RedisStore final : public Store {
  public:
    // Tries one connection at once (so that health is known from the start); never throws
    // when Redis is down.
    explicit RedisStore(RedisConfig config);
    ~RedisStore() override;
    RedisStore(const RedisStore&) = delete;
    RedisStore& operator=(const RedisStore&) = delete;

    std::optional<std::string> get(const std::string& key) override;
    bool put(const std::string& key, std::string_view payload) override;
    // SET at commit(), as put(), the record checksummed with the caller's digest where given.
    std::unique_ptr<StagedPut> stage(const std::string& key, std::string_view payload,
                                     const StageOptions& options) override;
    void erase(const std::string& key) override;

    std::string_view backend() const override { return "redis"; }
    std::string location() const override { return toString(config_.url); }
    bool reachable() override;       // PING, unless waiting out a backoff
    bool writable() const override;  // the last round trip worked
    StoreStats stats() const override;
    std::string lastError() const;  // why it is unreachable ("" when reachable)
    void setStateListener(StateChanges::Listener listener) override {
        changes_.setListener(std::move(listener));
    }

  private:
    struct ContextDeleter {
        void operator()(redisContext* c) const;
    };
    struct ReplyDeleter {
        void operator()(redisReply* r) const;
    };
    using Conn = std::unique_ptr<redisContext, ContextDeleter>;
    using Reply = std::unique_ptr<redisReply, ReplyDeleter>;

    class Staged;
    bool set(const std::string& key, const std::string& record);  // SET of an encoded record
    // One command; nullptr when Redis could not be reached (an error reply is a reply).
    Reply command(const std::vector<std::string_view>& argv);
    Conn connect();  // nullptr while backing off or on failure (which starts a backoff)
    void markDown(const std::string& why);
    void markUp();

    const RedisConfig config_;
    mutable std::mutex mutex_;
    std::vector<Conn> idle_;
    bool up_ = false;
    std::chrono::steady_clock::time_point retryAt_{};
    std::chrono::milliseconds backoff_{0};
    std::string lastError_;
    std::atomic<bool> getex_{true};  // GETEX exists (Redis >= 6.2); else GET
    std::atomic<std::uint64_t> corrupt_{0}, writeFailures_{0}, errors_{0};
    StateChanges changes_;  // unreachable, reachable again
};

}  // namespace probe::server
