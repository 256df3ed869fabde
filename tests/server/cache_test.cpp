// The cache tiers without sockets: the memory LRU's byte bound, the disk store's atomic
// checksummed files (corruption and truncation are misses, never values), its eviction by
// oldest access, and both surviving a restart.
#include "storage/cache.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <system_error>
#include <thread>

#include "probe/sha256.h"
#include "storage/disk_store.h"
#include "storage/memory_lru.h"

namespace fs = std::filesystem;
using namespace probe::server;

namespace {

Bytes bytes(const std::string& s) { return std::make_shared<const std::string>(s); }

struct TempDir {
    fs::path path;
    TempDir() {
        std::string tmpl = (fs::temp_directory_path() / "probe-cache-test-XXXXXX").string();
        path = mkdtemp(tmpl.data());
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeAll(const fs::path& p, const std::string& data) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << data;
}

}  // namespace

TEST(MemoryLru, HitsAndMisses) {
    MemoryLru lru(1000);
    EXPECT_EQ(lru.get("a"), nullptr);
    lru.put("a", bytes("alpha"));
    ASSERT_NE(lru.get("a"), nullptr);
    EXPECT_EQ(*lru.get("a"), "alpha");
    EXPECT_EQ(lru.bytes(), 1u + 5u);
    lru.put("a", bytes("beta!!"));  // replace: accounting follows
    EXPECT_EQ(lru.bytes(), 1u + 6u);
    EXPECT_EQ(lru.entries(), 1u);
}

TEST(MemoryLru, EvictsLeastRecentlyUsedToFitTheByteBound) {
    MemoryLru lru(30);  // three entries of 1 + 9 bytes
    lru.put("a", bytes(std::string(9, 'a')));
    lru.put("b", bytes(std::string(9, 'b')));
    lru.put("c", bytes(std::string(9, 'c')));
    ASSERT_NE(lru.get("a"), nullptr);  // a is now the newest: b is the oldest
    lru.put("d", bytes(std::string(9, 'd')));
    EXPECT_EQ(lru.get("b"), nullptr);
    EXPECT_NE(lru.get("a"), nullptr);
    EXPECT_NE(lru.get("c"), nullptr);
    EXPECT_NE(lru.get("d"), nullptr);
    EXPECT_LE(lru.bytes(), 30u);
    EXPECT_EQ(lru.evictions(), 1u);
}

TEST(MemoryLru, ValueLargerThanCapacityIsNotKept) {
    MemoryLru lru(10);
    lru.put("small", bytes("x"));
    lru.put("big", bytes(std::string(100, 'x')));
    EXPECT_EQ(lru.get("big"), nullptr);
    EXPECT_NE(lru.get("small"), nullptr);
    MemoryLru off(0);
    off.put("a", bytes("a"));
    EXPECT_EQ(off.get("a"), nullptr);
}

TEST(DiskStore, RoundTripAndRestart) {
    TempDir dir;
    const std::string payload("binary\0payload\n\xff", 16);
    {
        DiskStore store(dir.path, 1 << 20);
        EXPECT_FALSE(store.get("k").has_value());
        ASSERT_TRUE(store.put("k", payload));
        EXPECT_EQ(store.get("k").value(), payload);
        EXPECT_TRUE(store.writable());
    }
    DiskStore again(dir.path, 1 << 20);  // a new process over the same folder
    EXPECT_EQ(again.stats().entries, 1u);
    EXPECT_EQ(again.get("k").value(), payload);
    // No temp files are left behind by a successful write.
    EXPECT_TRUE(fs::is_empty(dir.path / "tmp"));
}

TEST(DiskStore, FlippedByteIsDetectedAndDropped) {
    TempDir dir;
    DiskStore store(dir.path, 1 << 20);
    ASSERT_TRUE(store.put("k", std::string(1000, 'v')));
    const fs::path file = store.pathFor("k");
    std::string data = readAll(file);
    data[data.size() - 10] ^= 0x01;
    writeAll(file, data);
    EXPECT_FALSE(store.get("k").has_value());
    EXPECT_FALSE(fs::exists(file));  // dropped, so that it is recomputed and rewritten
    EXPECT_EQ(store.stats().corrupt, 1u);
    EXPECT_EQ(store.stats().entries, 0u);
    ASSERT_TRUE(store.put("k", std::string(1000, 'v')));
    EXPECT_EQ(store.get("k").value(), std::string(1000, 'v'));
}

TEST(DiskStore, TruncatedOrExtendedFileIsAMiss) {
    TempDir dir;
    DiskStore store(dir.path, 1 << 20);
    ASSERT_TRUE(store.put("t", std::string(500, 't')));
    ASSERT_TRUE(store.put("e", std::string(500, 'e')));
    fs::resize_file(store.pathFor("t"), fs::file_size(store.pathFor("t")) - 1);
    writeAll(store.pathFor("e"), readAll(store.pathFor("e")) + "x");
    EXPECT_FALSE(store.get("t").has_value());
    EXPECT_FALSE(store.get("e").has_value());
    EXPECT_EQ(store.stats().corrupt, 2u);
    // A file emptied by a crash (zero length) and one with a damaged header too.
    ASSERT_TRUE(store.put("z", "zzz"));
    writeAll(store.pathFor("z"), "");
    EXPECT_FALSE(store.get("z").has_value());
    ASSERT_TRUE(store.put("h", "hhh"));
    std::string h = readAll(store.pathFor("h"));
    h[0] = 'X';
    writeAll(store.pathFor("h"), h);
    EXPECT_FALSE(store.get("h").has_value());
}

TEST(DiskStore, FileOfAnotherKeyIsNotServed) {
    TempDir dir;
    DiskStore store(dir.path, 1 << 20);
    ASSERT_TRUE(store.put("a", "value of a"));
    ASSERT_TRUE(store.put("b", "value of b"));
    fs::copy_file(store.pathFor("a"), store.pathFor("b"), fs::copy_options::overwrite_existing);
    EXPECT_FALSE(store.get("b").has_value());
    EXPECT_EQ(store.get("a").value(), "value of a");
}

TEST(DiskStore, DecodeRejectsEveryDamagedForm) {
    const std::string file = DiskStore::encode("key", "payload");
    EXPECT_EQ(DiskStore::decode("key", file).value(), "payload");
    EXPECT_FALSE(DiskStore::decode("other", file));
    for (std::size_t cut = 0; cut < file.size(); ++cut)
        EXPECT_FALSE(DiskStore::decode("key", file.substr(0, cut))) << "cut at " << cut;
    for (std::size_t i = 0; i < file.size(); ++i) {
        std::string damaged = file;
        damaged[i] ^= 0x20;
        EXPECT_FALSE(DiskStore::decode("key", damaged)) << "byte " << i;
    }
}

// Files written before the checksum became the payload's SHA-256 alone are still read.
TEST(DiskStore, VersionOneFilesAreStillRead) {
    const std::string key = "result/k", payload = "payload of version one";
    const std::string_view joined[] = {key, payload};
    auto file = [&](std::string_view magic, const std::string& sum) {
        return std::string(magic) + sum + " " + std::to_string(key.size()) + " " +
               std::to_string(payload.size()) + "\n" + key + payload;
    };
    EXPECT_EQ(DiskStore::decode(key, file("probe-cache 1\n", probe::sha256Hex(joined))).value(),
              payload);
    // Each version's checksum belongs to its own magic line only.
    EXPECT_FALSE(DiskStore::decode(key, file("probe-cache 1\n", probe::sha256Hex(payload))));
    EXPECT_FALSE(DiskStore::decode(key, file("probe-cache 2\n", probe::sha256Hex(joined))));
    EXPECT_EQ(DiskStore::decode(key, file("probe-cache 2\n", probe::sha256Hex(payload))).value(),
              payload);
    EXPECT_EQ(DiskStore::encode(key, payload), file("probe-cache 2\n", probe::sha256Hex(payload)));
}

// A caller's digest is the checksum as written: a wrong one makes an unreadable entry, never a
// wrong value.
TEST(DiskStore, StagedWithTheCallersDigest) {
    TempDir dir;
    DiskStore store(dir.path, 1 << 20);
    const std::string payload = "an upload's image";
    DiskStore::Staged right =
        store.stage("bytes/a", payload, {.sha256 = probe::sha256Hex(payload)});
    ASSERT_TRUE(store.commit(right));
    EXPECT_EQ(store.get("bytes/a").value(), payload);
    DiskStore::Staged wrong =
        store.stage("bytes/b", payload, {.sha256 = probe::sha256Hex("other")});
    ASSERT_TRUE(store.commit(wrong));
    EXPECT_FALSE(store.get("bytes/b"));
    EXPECT_EQ(store.stats().corrupt, 1u);
}

// commitAll stores every file of a batch that could be written and says which, the
// recomputable ones (fsynced after their rename) as the others; a staged file never committed
// leaves nothing behind.
TEST(DiskStore, CommitAllStoresTheBatchAndDropsWhatIsNotCommitted) {
    TempDir dir;
    DiskStore store(dir.path, 4096);
    const std::string big(8192, 'x');  // larger than the whole store: never stored
    StageOptions recomputable;
    recomputable.recomputable = true;
    DiskStore::Staged a = store.stage("a", "value of a"), tooBig = store.stage("big", big),
                      c = store.stage("c", "value of c", recomputable);
    DiskStore::Staged* const batch[] = {&a, &tooBig, &c};
    EXPECT_EQ(store.commitAll(batch), (std::vector<bool>{true, false, true}));
    EXPECT_EQ(store.get("a").value(), "value of a");
    EXPECT_FALSE(store.get("big"));
    EXPECT_EQ(store.get("c").value(), "value of c");
    EXPECT_FALSE(store.commit(a)) << "a committed file is not committed twice";
    for (bool again : {false, true}) {
        StageOptions options;
        options.recomputable = again;
        DiskStore::Staged dropped = store.stage("d", "value of d", options);
        EXPECT_FALSE(fs::is_empty(dir.path / "tmp"));
    }
    EXPECT_TRUE(fs::is_empty(dir.path / "tmp"));
    EXPECT_FALSE(store.get("d"));
    EXPECT_EQ(store.stats().entries, 2u);
}

TEST(DiskStore, EvictsOldestAccessFirstAndKeepsTheOrderAcrossRestarts) {
    TempDir dir;
    const std::string value(1000, 'x');
    const std::uint64_t one = DiskStore::encode("a", value).size();
    {
        DiskStore store(dir.path, 3 * one + one / 2);  // room for three
        ASSERT_TRUE(store.put("a", value));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ASSERT_TRUE(store.put("b", value));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ASSERT_TRUE(store.put("c", value));
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ASSERT_TRUE(store.get("a"));  // b is now the oldest access
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ASSERT_TRUE(store.put("d", value));
        EXPECT_FALSE(store.get("b").has_value());
        EXPECT_EQ(store.stats().evictions, 1u);
        EXPECT_EQ(store.stats().entries, 3u);
        EXPECT_LE(store.stats().bytes, 3 * one + one / 2);
    }
    // Order now (oldest first): c, a, d. A restart keeps it.
    DiskStore again(dir.path, 3 * one + one / 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_TRUE(again.put("e", value));
    EXPECT_FALSE(again.get("c").has_value());
    EXPECT_TRUE(again.get("a").has_value());
    EXPECT_TRUE(again.get("d").has_value());
    EXPECT_TRUE(again.get("e").has_value());
}

TEST(DiskStore, SmallerBoundOnRestartEvicts) {
    TempDir dir;
    const std::string value(1000, 'x');
    {
        DiskStore store(dir.path, 1 << 20);
        for (int i = 0; i < 10; ++i) {
            std::string key(1, 'k');
            key += std::to_string(i);
            ASSERT_TRUE(store.put(key, value));
        }
    }
    const std::uint64_t one = DiskStore::encode("k0", value).size();
    DiskStore small(dir.path, 2 * one);
    EXPECT_EQ(small.stats().entries, 2u);
    EXPECT_LE(small.stats().bytes, 2 * one);
}

TEST(DiskStore, LeftoverTempFilesAreRemovedOnStart) {
    TempDir dir;
    { DiskStore store(dir.path, 1 << 20); }
    writeAll(dir.path / "tmp" / "dead.123.1.tmp", "half-written");
    DiskStore store(dir.path, 1 << 20);
    EXPECT_TRUE(fs::is_empty(dir.path / "tmp"));
    EXPECT_EQ(store.stats().entries, 0u);
}

TEST(DiskStore, UnusableFolderFailsAsValues) {
    TempDir dir;
    writeAll(dir.path / "file", "not a folder");
    DiskStore store(dir.path / "file" / "cache", 1 << 20);
    EXPECT_FALSE(store.writable());
    EXPECT_FALSE(store.put("k", "v"));
    EXPECT_FALSE(store.get("k").has_value());
    EXPECT_EQ(store.stats().writeFailures, 1u);
    DiskStore off(dir.path / "off", 0);  // disabled
    EXPECT_FALSE(off.put("k", "v"));
    EXPECT_FALSE(off.get("k").has_value());
}

// A failed put stands (errno text in stats, not writable) until a file as large fits: the
// small writes that follow it do not clear it, the writability check reserving its size does.
TEST(DiskStore, FailedBigWriteStandsUntilAFileAsLargeFits) {
    TempDir dir;
    DiskStore store(dir.path / "cache", 8 << 20);
    ASSERT_TRUE(store.writable());
    const auto oldHandler = std::signal(SIGXFSZ, SIG_IGN);  // EFBIG instead of a kill
    rlimit old{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
    rlimit small = old;
    small.rlim_cur = 64 * 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    const bool bigStored = store.put("big", std::string(256 * 1024, 'b'));
    const bool smallStored = store.put("small", "s");
    const bool writableUnderLimit = store.writable();
    const DiskStoreStats failed = store.stats();
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, oldHandler);
    EXPECT_FALSE(bigStored);
    EXPECT_TRUE(smallStored);
    EXPECT_FALSE(writableUnderLimit);
    EXPECT_EQ(failed.writeFailures, 1u);
    EXPECT_EQ(failed.lastWriteError, std::generic_category().message(EFBIG));
    EXPECT_TRUE(store.writable());  // the limit lifted: 256 KiB can be reserved again
    EXPECT_EQ(store.stats().lastWriteError, "");
    // And a real put as large clears it too.
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    std::signal(SIGXFSZ, SIG_IGN);
    const bool again = store.put("big", std::string(256 * 1024, 'c'));
    ::setrlimit(RLIMIT_FSIZE, &old);
    std::signal(SIGXFSZ, oldHandler);
    EXPECT_FALSE(again);
    EXPECT_FALSE(store.stats().lastWriteError.empty());
    EXPECT_TRUE(store.put("big", std::string(256 * 1024, 'd')));
    EXPECT_EQ(store.stats().lastWriteError, "");
}

TEST(Cache, DiskHitIsPromotedToMemory) {
    TempDir dir;
    {
        Cache cache({dir.path, 1 << 20, 1 << 20});
        ASSERT_TRUE(cache.put("k", bytes("value")));
        CacheTier tier = CacheTier::None;
        EXPECT_EQ(*cache.get("k", &tier), "value");
        EXPECT_EQ(tier, CacheTier::Memory);
    }
    Cache cache({dir.path, 1 << 20, 1 << 20});  // restart: memory is empty
    CacheTier tier = CacheTier::None;
    EXPECT_EQ(*cache.get("k", &tier), "value");
    EXPECT_EQ(tier, CacheTier::Disk);
    EXPECT_EQ(*cache.get("k", &tier), "value");
    EXPECT_EQ(tier, CacheTier::Memory);
    EXPECT_EQ(cache.get("missing", &tier), nullptr);
    EXPECT_EQ(tier, CacheTier::None);
    CacheStats s = cache.stats();
    EXPECT_EQ(s.diskHits, 1u);
    EXPECT_EQ(s.memoryHits, 1u);
    EXPECT_EQ(s.misses, 1u);
    EXPECT_EQ(s.disk.entries, 1u);
}

// A checked read: a store value the check refuses is erased and is a miss, never promoted; one it
// accepts is promoted, and the memory tier then answers without checking again.
TEST(Cache, CheckedReadRefusesBeforeThePromotion) {
    TempDir dir;
    {
        Cache cache({dir.path, 1 << 20, 1 << 20});
        ASSERT_TRUE(cache.put("good", bytes("value")));
        ASSERT_TRUE(cache.put("bad", bytes("other")));
    }
    Cache cache({dir.path, 1 << 20, 1 << 20});  // restart: memory is empty
    int checks = 0;
    auto isValue = [&](std::string_view v) { return ++checks, v == "value"; };
    CacheTier tier = CacheTier::None;
    EXPECT_EQ(cache.getChecked("bad", isValue, &tier), nullptr);
    EXPECT_EQ(tier, CacheTier::None);
    EXPECT_FALSE(cache.disk().get("bad")) << "refused: erased from the store";
    EXPECT_EQ(*cache.getChecked("good", isValue, &tier), "value");
    EXPECT_EQ(tier, CacheTier::Disk);
    EXPECT_EQ(*cache.getChecked("good", isValue, &tier), "value");
    EXPECT_EQ(tier, CacheTier::Memory);
    EXPECT_EQ(checks, 2) << "the memory hit is not checked again";
}

TEST(Cache, CorruptDiskEntryIsAMissEvenWithoutMemory) {
    TempDir dir;
    {
        Cache cache({dir.path, 1 << 20, 1 << 20});
        ASSERT_TRUE(cache.put("k", bytes(std::string(100, 'v'))));
    }
    Cache cache({dir.path, 1 << 20, 1 << 20});
    fs::path file = cache.disk().pathFor("k");
    std::string data = readAll(file);
    data.back() ^= 1;
    writeAll(file, data);
    EXPECT_EQ(cache.get("k"), nullptr);
    EXPECT_EQ(cache.stats().disk.corrupt, 1u);
}
