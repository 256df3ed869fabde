#include "storage/redis_store.h"

#include <hiredis.h>
#include <sys/time.h>

#include <algorithm>
#include <charconv>

#include "storage/disk_store.h"

namespace probe::server {
namespace {

using Clock = std::chrono::steady_clock;

timeval toTimeval(std::chrono::milliseconds ms) {
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(ms.count() / 1000);
    tv.tv_usec = static_cast<suseconds_t>((ms.count() % 1000) * 1000);
    return tv;
}

bool parseInt(std::string_view text, int lo, int hi, int& out) {
    int v = 0;
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || v < lo || v > hi)
        return false;
    out = v;
    return true;
}

bool isStatusOk(const redisReply* r) {
    return r && r->type == REDIS_REPLY_STATUS && std::string_view(r->str, r->len) == "OK";
}

// One command with binary-safe arguments (their lengths passed); null on a connection error.
redisReply* runCommand(redisContext* c, const std::vector<std::string_view>& args) {
    std::vector<const char*> argv;
    std::vector<std::size_t> lens;
    for (auto a : args) {
        argv.push_back(a.data());
        lens.push_back(a.size());
    }
    return static_cast<redisReply*>(
        redisCommandArgv(c, int(argv.size()), argv.data(), lens.data()));
}

}  // namespace

std::optional<RedisUrl> parseRedisUrl(std::string_view url, std::string* error) {
    auto fail = [&](const std::string& why) -> std::optional<RedisUrl> {
        if (error) *error = why;
        return std::nullopt;
    };
    constexpr std::string_view kScheme = "redis://";
    if (url.substr(0, kScheme.size()) != kScheme)
        return fail("expects redis://HOST[:PORT][/DB], got '" + std::string(url) + "'");
    std::string_view rest = url.substr(kScheme.size());
    RedisUrl out;
    if (auto at = rest.rfind('@'); at != std::string_view::npos) {
        std::string_view user = rest.substr(0, at);
        if (user.empty() || user[0] != ':' || user.size() < 2)
            return fail("expects redis://:PASSWORD@HOST[:PORT][/DB] (no user name)");
        out.password = std::string(user.substr(1));
        rest = rest.substr(at + 1);
    }
    if (auto slash = rest.find('/'); slash != std::string_view::npos) {
        std::string_view db = rest.substr(slash + 1);
        if (!db.empty() && !parseInt(db, 0, 1 << 20, out.db))
            return fail("the database after '/' must be a number, got '" + std::string(db) + "'");
        rest = rest.substr(0, slash);
    }
    if (auto colon = rest.find(':'); colon != std::string_view::npos) {
        if (!parseInt(rest.substr(colon + 1), 1, 65535, out.port))
            return fail("the port must be in [1, 65535], got '" +
                        std::string(rest.substr(colon + 1)) + "'");
        rest = rest.substr(0, colon);
    }
    if (rest.empty()) return fail("expects a host: redis://HOST[:PORT][/DB]");
    out.host = std::string(rest);
    return out;
}

std::string toString(const RedisUrl& url) {
    return "redis://" + url.host + ":" + std::to_string(url.port) + "/" + std::to_string(url.db);
}

void RedisStore::ContextDeleter::operator()(redisContext* c) const { redisFree(c); }
void RedisStore::ReplyDeleter::operator()(redisReply* r) const { freeReplyObject(r); }

RedisStore::RedisStore(RedisConfig config) : config_(std::move(config)) {
    backoff_ = config_.backoffMin;
    if (Conn c = connect()) {
        std::lock_guard lock(mutex_);
        idle_.push_back(std::move(c));
    }
}

RedisStore::~RedisStore() = default;

void RedisStore::markDown(const std::string& why) {
    std::lock_guard lock(mutex_);
    backoff_ = up_ ? config_.backoffMin : std::min(config_.backoffMax, backoff_ * 2);
    up_ = false;
    retryAt_ = Clock::now() + backoff_;
    lastError_ = why;
    idle_.clear();  // they point at the same server: none is trusted any more
    changes_.report(false, why);
}

void RedisStore::markUp() {
    std::lock_guard lock(mutex_);
    if (!up_) backoff_ = config_.backoffMin;
    up_ = true;
    lastError_.clear();
    changes_.report(true);
}

RedisStore::Conn RedisStore::connect() {
    {
        std::lock_guard lock(mutex_);
        if (!up_ && Clock::now() < retryAt_) return nullptr;
        // Callers that arrive while this attempt runs fail fast instead of piling up on it.
        if (!up_) retryAt_ = Clock::now() + config_.connectTimeout;
    }
    Conn c(redisConnectWithTimeout(config_.url.host.c_str(), config_.url.port,
                                   toTimeval(config_.connectTimeout)));
    if (!c || c->err) {
        ++errors_;
        markDown(c ? std::string("connect: ") + c->errstr : "connect: out of memory");
        return nullptr;
    }
    redisSetTimeout(c.get(), toTimeval(config_.commandTimeout));
    redisEnableKeepAlive(c.get());
    auto setup = [&](const std::vector<std::string_view>& args, const char* what) {
        Reply r(runCommand(c.get(), args));
        if (isStatusOk(r.get())) return true;
        ++errors_;
        markDown(std::string(what) + ": " +
                 (r && r->type == REDIS_REPLY_ERROR ? std::string(r->str, r->len)
                                                    : std::string(c->errstr)));
        return false;
    };
    if (!config_.url.password.empty() && !setup({"AUTH", config_.url.password}, "AUTH"))
        return nullptr;
    if (config_.url.db != 0 && !setup({"SELECT", std::to_string(config_.url.db)}, "SELECT"))
        return nullptr;
    markUp();
    return c;
}

RedisStore::Reply RedisStore::command(const std::vector<std::string_view>& args) {
    // A pooled connection may have died with a restarted server: one retry on a fresh one.
    for (int attempt = 0; attempt < 2; ++attempt) {
        Conn c;
        bool pooled = false;
        {
            std::lock_guard lock(mutex_);
            if (!idle_.empty()) {
                c = std::move(idle_.back());
                idle_.pop_back();
                pooled = true;
            }
        }
        if (!c && !(c = connect())) return nullptr;
        Reply r(runCommand(c.get(), args));
        if (!r || c->err) {
            if (pooled && attempt == 0) {  // the others went stale with it
                std::lock_guard lock(mutex_);
                idle_.clear();
                continue;
            }
            ++errors_;
            markDown(std::string(args.empty() ? "" : std::string(args[0])) + ": " + c->errstr);
            return nullptr;
        }
        markUp();
        {
            std::lock_guard lock(mutex_);
            if (idle_.size() < config_.maxIdle) idle_.push_back(std::move(c));
        }
        return r;
    }
    return nullptr;
}

std::optional<std::string> RedisStore::get(const std::string& key) {
    const std::string k = config_.prefix + key;
    const std::string ttl = std::to_string(config_.ttlSeconds);
    Reply r;
    if (getex_ && config_.ttlSeconds > 0) {
        r = command({"GETEX", k, "EX", ttl});
        if (r && r->type == REDIS_REPLY_ERROR &&
            std::string_view(r->str, r->len).find("unknown command") != std::string_view::npos) {
            getex_ = false;  // Redis before 6.2
            r.reset();
        }
    }
    if (!r) r = command({"GET", k});
    if (!r) return std::nullopt;
    if (r->type == REDIS_REPLY_NIL) return std::nullopt;
    if (r->type != REDIS_REPLY_STRING) {
        ++errors_;
        return std::nullopt;
    }
    auto payload = DiskStore::decode(key, std::string_view(r->str, r->len));
    if (!payload) {
        ++corrupt_;
        command({"DEL", k});
    }
    return payload;
}

// Nothing is sent ahead; the record is encoded at commit (held no longer than the SET), with
// the caller's digest as its checksum where given.
class RedisStore::Staged final : public StagedPut {
  public:
    Staged(RedisStore& store, std::string key, std::string_view payload, std::string sha256)
        : store_(store), key_(std::move(key)), payload_(payload), sha256_(std::move(sha256)) {}
    bool commit() override { return store_.set(key_, DiskStore::encode(key_, payload_, sha256_)); }

  private:
    RedisStore& store_;
    std::string key_;
    std::string_view payload_;
    std::string sha256_;
};

bool RedisStore::put(const std::string& key, std::string_view payload) {
    return set(key, DiskStore::encode(key, payload));
}

std::unique_ptr<StagedPut> RedisStore::stage(const std::string& key, std::string_view payload,
                                             const StageOptions& options) {
    return std::make_unique<Staged>(*this, key, payload, std::string(options.sha256));
}

bool RedisStore::set(const std::string& key, const std::string& record) {
    const std::string k = config_.prefix + key;
    const std::string ttl = std::to_string(config_.ttlSeconds);
    Reply r = config_.ttlSeconds > 0 ? command({"SET", k, record, "EX", ttl})
                                     : command({"SET", k, record});
    if (isStatusOk(r.get())) return true;
    ++writeFailures_;
    if (r) ++errors_;  // an error reply (e.g. OOM with maxmemory and noeviction)
    return false;
}

void RedisStore::erase(const std::string& key) { command({"DEL", config_.prefix + key}); }

bool RedisStore::reachable() {
    {
        std::lock_guard lock(mutex_);
        if (!up_ && Clock::now() < retryAt_) return false;
    }
    Reply r = command({"PING"});
    return r && r->type == REDIS_REPLY_STATUS;
}

bool RedisStore::writable() const {
    std::lock_guard lock(mutex_);
    return up_;
}

StoreStats RedisStore::stats() const {
    StoreStats s;
    s.corrupt = corrupt_;
    s.writeFailures = writeFailures_;
    s.errors = errors_;
    s.lastWriteError = lastError();  // here: why the last round trip failed, reads included
    return s;
}

std::string RedisStore::lastError() const {
    std::lock_guard lock(mutex_);
    return lastError_;
}

}  // namespace probe::server
