// Content store on disk: one file per key under DIR/objects/xx/<sha256(key)>, each written
// atomically (temp file in DIR/tmp, fsync, rename, fsync of the folder; a value that can be
// computed again renamed before its fsync) with a header that carries the SHA-256 of the
// payload and the lengths of key and payload. A read verifies all of it; a
// corrupted or truncated file is deleted and reported as a miss, never returned. The total
// size is bounded: the entries accessed longest ago go first (access times are kept in the
// files' mtimes, so the order survives a restart). Thread-safe; IO errors are values.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "storage/state_changes.h"
#include "storage/store.h"

namespace probe::server {

// The disk store's figures are the store interface's (its `errors` stay 0: no round trips).
using DiskStoreStats = StoreStats;

class DiskStore {
  public:
    // Creates the folders when missing and indexes what a previous run left. capacityBytes 0
    // disables the store (every get misses, every put is skipped).
    DiskStore(std::filesystem::path dir, std::uint64_t capacityBytes);

    std::optional<std::string> get(const std::string& key);
    // false: not stored. For values that can be computed again (results, previews): written
    // as a recomputable staged value (below), so one journal commit stores it.
    bool put(const std::string& key, std::string_view payload);

    // put() in two steps, for a value that is known before it may be stored: stage() writes
    // and fsyncs its temp file (nothing of it is visible yet; the slow part, done ahead),
    // commit() renames it into objects/ and fsyncs the folder (false: not stored, as put()).
    // A recomputable value (StageOptions) is written and its writeback started, and fsynced
    // by commit() after its rename. A staged file that is not committed is removed with its
    // Staged (and by the next start after a crash).
    class Staged {
      public:
        Staged() = default;
        Staged(Staged&& o) noexcept;
        Staged(const Staged&) = delete;
        Staged& operator=(const Staged&) = delete;
        Staged& operator=(Staged&&) = delete;
        ~Staged();

      private:
        friend class DiskStore;
        std::filesystem::path tmp_, path_;  // path_ empty: nothing to store
        int fd_ = -1;  // a recomputable value's temp file, open until its fsync
        std::uint64_t size_ = 0;
        int err_ = 0;  // errno of the failed write (0: written)
        bool newFolder_ = false;
        bool recomputable_ = false;
    };
    // `options.sha256`: the checksum where the caller has it, else computed here.
    Staged stage(const std::string& key, std::string_view payload,
                 const StageOptions& options = {});
    bool commit(Staged& staged);
    // Several staged files stored as one step: every rename in their order, then the fsyncs
    // of the recomputable ones, then each folder fsynced once. One journal commit then carries
    // the batch (on ext4 the first fsync commits every rename before it), where a commit per
    // file would make one journal commit each. Whether each was stored, as commit(). A value
    // that is not recomputable depends on those before it: it is stored only if each of them
    // was (an upload's record is never on disk without its image), and taken out of objects/
    // again when one of them fails at its folder's fsync.
    std::vector<bool> commitAll(std::span<Staged* const> batch);
    void erase(const std::string& key);

    // True when a file can be created in the store now (checked by doing it). A failed put is
    // remembered with its errno and size: until a write at least that large works again (a
    // later put, or this check reserving that many bytes with posix_fallocate), the store is
    // not writable. A tiny probe alone would pass on a full disk or under a file size limit,
    // and so would the small writes that follow a big failed one.
    bool writable() const;
    // Told once when writes start failing (with the first failure's error) and once when they
    // work again.
    void setStateListener(StateChanges::Listener listener) { changes_.setListener(std::move(listener)); }
    DiskStoreStats stats() const;
    const std::filesystem::path& dir() const { return dir_; }
    std::filesystem::path pathFor(const std::string& key) const;  // where `key` lives
    // Testing only (--debug-disk-write-delay-ms): every put writes half of its temp file,
    // sleeps this long, then writes the rest, so that a kill lands mid-write.
    void setDebugWriteDelayMs(unsigned ms) { debugWriteDelayMs_ = ms; }
    // Testing only (--debug-disk-fail): writes of keys starting with `keyPrefix` fail with
    // ENOSPC (empty: none), or with `folders` every folder fsync fails with EIO; either way
    // the health check's write fails too, as on a real full or failing disk.
    void setDebugFailure(std::string keyPrefix, bool folders) {
        debugFailPrefix_ = std::move(keyPrefix);
        debugFailFolders_ = folders;
    }

    // The file format, exposed for tests.
    // `payloadSha256`: the payload's SHA-256 in hex where the caller has it (as stage()).
    static std::string encode(const std::string& key, std::string_view payload,
                              std::string_view payloadSha256 = {});
    // The payload when `file` is a valid entry for `key`.
    static std::optional<std::string> decode(const std::string& key, std::string_view file);

  private:
    struct Entry {
        std::uint64_t size = 0;
        std::uint64_t tick = 0;  // larger = accessed more recently
    };
    void scan();
    void indexLocked(const std::string& name, std::uint64_t size);  // a file just stored
    void touchLocked(const std::string& name, Entry& entry);
    void forgetLocked(const std::string& name);
    void evictLocked(const std::string& keep);
    void noteWriteLocked(bool ok, int err, std::uint64_t size) const;

    std::filesystem::path dir_, objects_, tmp_;
    const std::uint64_t capacity_;
    mutable std::mutex mutex_;
    std::unordered_map<std::string, Entry> index_;   // by file name (hex)
    std::map<std::uint64_t, std::string> byAccess_;  // tick -> file name
    std::uint64_t nextTick_ = 1;
    std::uint64_t bytes_ = 0;
    std::uint64_t evictions_ = 0, corrupt_ = 0, writeFailures_ = 0;
    mutable std::uint64_t tempCounter_ = 0;
    // The standing write failure (0: none): the errno of the first write that failed, the
    // size of the largest file that could not be written since, and a serial so that a check
    // does not clear a failure newer than itself.
    mutable int failedErrno_ = 0;
    mutable std::uint64_t failedSize_ = 0, failureSerial_ = 0;
    std::atomic<unsigned> debugWriteDelayMs_{0};
    mutable StateChanges changes_;
    std::string debugFailPrefix_;  // set before serving, read only after
    bool debugFailFolders_ = false;
};

}  // namespace probe::server
