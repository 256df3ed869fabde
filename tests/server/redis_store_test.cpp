// The Redis cache backend without a Redis server: URLs, the --cache options, and a store
// whose server is not there (every call fails fast, nothing throws, the memory tier still
// answers). The live tests (a real redis-server, replicas, nginx) are in replicas_test.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "storage/cache.h"
#include "options.h"
#include "options_support.h"
#include "storage/redis_store.h"

using namespace probe::server;
namespace fs = std::filesystem;

namespace {

using probe::server::test_support::parse;

// A loopback port nothing listens on (port 1 needs root to bind, and nothing does here).
constexpr int kClosedPort = 1;

}  // namespace

TEST(RedisUrl, Parses) {
    auto u = parseRedisUrl("redis://127.0.0.1:6380");
    ASSERT_TRUE(u);
    EXPECT_EQ(u->host, "127.0.0.1");
    EXPECT_EQ(u->port, 6380);
    EXPECT_EQ(u->db, 0);
    EXPECT_EQ(u->password, "");
    u = parseRedisUrl("redis://cache");
    ASSERT_TRUE(u);
    EXPECT_EQ(u->host, "cache");
    EXPECT_EQ(u->port, 6379);
    u = parseRedisUrl("redis://:s3cret@redis:7000/2");
    ASSERT_TRUE(u);
    EXPECT_EQ(u->host, "redis");
    EXPECT_EQ(u->port, 7000);
    EXPECT_EQ(u->db, 2);
    EXPECT_EQ(u->password, "s3cret");
    EXPECT_EQ(toString(*u), "redis://redis:7000/2");  // no password in logs or /healthz
}

TEST(RedisUrl, Rejects) {
    std::string error;
    for (const char* bad : {"", "redis:/x", "http://h:1", "redis://", "redis://h:0",
                            "redis://h:65536", "redis://h:x", "redis://h/db", "redis://user:p@h",
                            "redis://:@h"}) {
        error.clear();
        EXPECT_FALSE(parseRedisUrl(bad, &error)) << bad;
        EXPECT_FALSE(error.empty()) << bad;
    }
}

TEST(RedisOptions, CacheAndTtl) {
    auto o = parse({});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.cache, "disk");
    EXPECT_EQ(o.options.cacheTtlS, 7u * 24 * 3600);
    o = parse({"--cache", "redis://127.0.0.1:6390", "--cache-ttl-s", "60"});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.cache, "redis://127.0.0.1:6390");
    EXPECT_EQ(o.options.cacheTtlS, 60u);
    o = parse({}, {{"PROBE_CACHE", "redis://r:1"}, {"PROBE_CACHE_TTL_S", "0"}});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.cache, "redis://r:1");
    EXPECT_EQ(o.options.cacheTtlS, 0u);
    EXPECT_EQ(parse({"--cache", "redis://r:1"}, {{"PROBE_CACHE", "disk"}}).options.cache,
              "redis://r:1");
    EXPECT_NE(parse({"--cache", "memcached://x"}).error.find("--cache"), std::string::npos);
    EXPECT_NE(parse({"--cache", "redis://h:99999"}).error.find("port"), std::string::npos);
    EXPECT_NE(parse({"--cache-ttl-s", "-1"}).error, "");
    EXPECT_NE(usage().find("--cache "), std::string::npos);
    EXPECT_NE(usage().find("--cache-ttl-s"), std::string::npos);
}

TEST(RedisStore, UnreachableFailsFastAndNeverThrows) {
    RedisConfig config;
    config.url = *parseRedisUrl("redis://127.0.0.1:" + std::to_string(kClosedPort));
    config.backoffMin = std::chrono::milliseconds(50);
    config.backoffMax = std::chrono::milliseconds(200);
    RedisStore store(config);
    EXPECT_FALSE(store.reachable());
    EXPECT_FALSE(store.writable());
    EXPECT_NE(store.lastError(), "");
    EXPECT_EQ(store.backend(), "redis");
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < 1000; ++i) {
        EXPECT_FALSE(store.get("k").has_value());
        EXPECT_FALSE(store.put("k", "v"));
        store.erase("k");
    }
    // Refused connections are retried after the backoff only, not on every call.
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
    EXPECT_GE(store.stats().writeFailures, 1000u);
    EXPECT_GE(store.stats().errors, 1u);
    EXPECT_LT(store.stats().errors, 200u);
}

TEST(RedisStore, CacheWithUnreachableRedisStillHasMemory) {
    const fs::path dir = fs::temp_directory_path() / "probe-redis-unit-cache";
    CacheConfig config{dir, 1 << 20, 1 << 20};
    config.backend = "redis://127.0.0.1:" + std::to_string(kClosedPort);
    Cache cache(config);
    EXPECT_TRUE(cache.remote());
    EXPECT_EQ(cache.store().backend(), "redis");
    EXPECT_FALSE(cache.reachable());
    EXPECT_FALSE(cache.put("k", std::make_shared<const std::string>("v")));  // not shared
    CacheTier tier = CacheTier::None;
    ASSERT_NE(cache.get("k", &tier), nullptr);
    EXPECT_EQ(tier, CacheTier::Memory);
    EXPECT_EQ(cache.get("other", &tier), nullptr);
    EXPECT_EQ(tier, CacheTier::None);
    EXPECT_FALSE(cache.disk().put("x", "y"));  // the disk store is off with a remote one
    EXPECT_GE(cache.stats().disk.writeFailures, 1u);
    config.backend = "redis://";
    EXPECT_THROW(Cache{config}, std::invalid_argument);
    std::error_code ec;
    fs::remove_all(dir, ec);
}
