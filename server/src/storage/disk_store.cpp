#include "storage/disk_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <fstream>
#include <span>
#include <system_error>
#include <thread>
#include <vector>

#include "probe/document.h"

namespace probe::server {
namespace fs = std::filesystem;
namespace {

// Header: magic line, then "<checksum> <key bytes> <payload bytes>\n", then the key, then the
// payload. The checksum is the SHA-256 of the payload (version 2; the key is compared whole),
// so that an upload's id is its image's checksum; version 1, still read, summed key and
// payload.
constexpr std::string_view kRecordMagic = "probe-cache 2\n";
constexpr std::string_view kRecordMagicV1 = "probe-cache 1\n";

// Version 1's checksum: SHA-256 of key and payload one after the other (hashed in place).
std::string checksumV1(const std::string& key, std::string_view payload) {
    const std::string_view parts[] = {key, payload};
    return sha256Hex(parts);
}

// The magic line, the checksum line and the key: everything of a file before its payload.
std::string fileHead(const std::string& key, std::string_view payload,
                     std::string_view payloadSha256) {
    const std::string sum = payloadSha256.empty() ? sha256Hex(payload) : std::string(payloadSha256);
    return std::string(kRecordMagic) + sum + " " + std::to_string(key.size()) + " " +
           std::to_string(payload.size()) + "\n" + key;
}

bool writeAll(int fd, std::string_view data) {
    while (!data.empty()) {
        ssize_t n = ::write(fd, data.data(), data.size());
        if (n < 0 && errno == EINTR) continue;
        if (n == 0) errno = EIO;
        if (n <= 0) return false;
        data.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
}

// Bytes [from, to) of the concatenation of `parts`, written in order.
bool writeRange(int fd, std::span<const std::string_view> parts, std::size_t from, std::size_t to) {
    std::size_t at = 0;
    for (std::string_view part : parts) {
        const std::size_t begin = std::clamp(from, at, at + part.size());
        const std::size_t end = std::clamp(to, at, at + part.size());
        if (end > begin && !writeAll(fd, part.substr(begin - at, end - begin))) return false;
        at += part.size();
    }
    return true;
}

bool fsyncPath(const fs::path& dir) {
    int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return false;
    bool ok = ::fsync(fd) == 0;
    ::close(fd);
    return ok;
}

std::optional<std::string> readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) return std::nullopt;
    return data;
}

bool parseSize(std::string_view text, std::uint64_t& out) {
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    return ec == std::errc() && ptr == text.data() + text.size() && !text.empty();
}

bool isHexName(const std::string& name) {
    return name.size() == 64 && std::all_of(name.begin(), name.end(), [](char c) {
               return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
           });
}

}  // namespace

std::string DiskStore::encode(const std::string& key, std::string_view payload,
                              std::string_view payloadSha256) {
    std::string out = fileHead(key, payload, payloadSha256);
    out.append(payload);
    return out;
}

std::optional<std::string> DiskStore::decode(const std::string& key, std::string_view file) {
    const bool v1 = file.substr(0, kRecordMagicV1.size()) == kRecordMagicV1;
    if (!v1 && file.substr(0, kRecordMagic.size()) != kRecordMagic) return std::nullopt;
    file.remove_prefix(kRecordMagic.size());
    auto eol = file.find('\n');
    if (eol == std::string_view::npos || eol > 200) return std::nullopt;
    std::string_view line = file.substr(0, eol);
    file.remove_prefix(eol + 1);
    auto s1 = line.find(' ');
    auto s2 = s1 == std::string_view::npos ? s1 : line.find(' ', s1 + 1);
    if (s2 == std::string_view::npos) return std::nullopt;
    std::string_view sum = line.substr(0, s1);
    std::uint64_t keySize = 0, payloadSize = 0;
    if (!parseSize(line.substr(s1 + 1, s2 - s1 - 1), keySize) ||
        !parseSize(line.substr(s2 + 1), payloadSize))
        return std::nullopt;
    // Exact length: a truncated or extended file is damaged.
    if (keySize != key.size() || file.size() != keySize + payloadSize) return std::nullopt;
    if (file.substr(0, keySize) != key) return std::nullopt;
    std::string_view payload = file.substr(keySize);
    if ((v1 ? checksumV1(key, payload) : sha256Hex(payload)) != sum) return std::nullopt;
    return std::string(payload);
}

DiskStore::DiskStore(fs::path dir, std::uint64_t capacityBytes)
    : dir_(std::move(dir)),
      objects_(dir_ / "objects"),
      tmp_(dir_ / "tmp"),
      capacity_(capacityBytes) {
    if (capacity_ == 0) return;
    std::error_code ec;
    fs::create_directories(objects_, ec);
    fs::create_directories(tmp_, ec);
    // Temp files of a run that died mid-write are garbage.
    for (const auto& e : fs::directory_iterator(tmp_, ec)) fs::remove(e.path(), ec);
    scan();
}

void DiskStore::scan() {
    struct Found {
        std::string name;
        std::uint64_t size;
        fs::file_time_type mtime;
    };
    std::vector<Found> found;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(objects_, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        std::error_code e2;
        if (!it->is_regular_file(e2)) continue;
        std::string name = it->path().filename().string();
        if (!isHexName(name)) continue;
        auto size = it->file_size(e2);
        auto mtime = it->last_write_time(e2);
        if (!e2) found.push_back({name, size, mtime});
    }
    std::sort(found.begin(), found.end(),
              [](const Found& a, const Found& b) { return a.mtime < b.mtime; });
    std::lock_guard lock(mutex_);
    for (const auto& f : found) {
        Entry entry{f.size, nextTick_++};
        index_[f.name] = entry;
        byAccess_[entry.tick] = f.name;
        bytes_ += f.size;
    }
    evictLocked("");
}

fs::path DiskStore::pathFor(const std::string& key) const {
    std::string name = sha256Hex(key);
    return objects_ / name.substr(0, 2) / name;
}

std::optional<std::string> DiskStore::get(const std::string& key) {
    if (capacity_ == 0) return std::nullopt;
    const fs::path path = pathFor(key);
    const std::string name = path.filename().string();
    auto file = readFile(path);
    std::lock_guard lock(mutex_);
    auto it = index_.find(name);
    if (!file) {
        if (it != index_.end()) forgetLocked(name);
        return std::nullopt;
    }
    auto payload = decode(key, *file);
    if (!payload) {
        std::error_code ec;
        fs::remove(path, ec);
        if (it != index_.end()) forgetLocked(name);
        ++corrupt_;
        return std::nullopt;
    }
    if (it == index_.end()) {  // written by another process since the scan
        it = index_.emplace(name, Entry{file->size(), 0}).first;
        bytes_ += file->size();
    }
    touchLocked(name, it->second);
    // Keep the access order across restarts (best effort).
    ::utimensat(AT_FDCWD, path.c_str(), nullptr, 0);
    return payload;
}

bool DiskStore::put(const std::string& key, std::string_view payload) {
    StageOptions recomputable;
    recomputable.recomputable = true;
    Staged staged = stage(key, payload, recomputable);
    return commit(staged);
}

DiskStore::Staged::~Staged() {
    if (fd_ >= 0) ::close(fd_);
    if (tmp_.empty()) return;
    std::error_code ec;
    fs::remove(tmp_, ec);
}

DiskStore::Staged::Staged(Staged&& o) noexcept
    : tmp_(std::move(o.tmp_)),
      path_(std::move(o.path_)),
      fd_(o.fd_),
      size_(o.size_),
      err_(o.err_),
      newFolder_(o.newFolder_),
      recomputable_(o.recomputable_) {
    o.tmp_.clear();
    o.fd_ = -1;
}

DiskStore::Staged DiskStore::stage(const std::string& key, std::string_view payload,
                                   const StageOptions& options) {
    Staged staged;
    staged.recomputable_ = options.recomputable;
    if (capacity_ == 0) return staged;
    // The file is its head and the payload, written from where they are (no encoded copy).
    const std::string head = fileHead(key, payload, options.sha256);
    const std::string_view file[] = {head, payload};
    staged.size_ = head.size() + payload.size();
    if (staged.size_ > capacity_) return staged;
    staged.path_ = pathFor(key);
    std::error_code ec;
    staged.newFolder_ = fs::create_directories(staged.path_.parent_path(), ec);
    std::uint64_t serial;
    {
        std::lock_guard lock(mutex_);
        serial = ++tempCounter_;
    }
    const fs::path tmp =
        tmp_ / (staged.path_.filename().string() + "." + std::to_string(::getpid()) + "." +
                std::to_string(serial) + ".tmp");
    int err = 0;  // errno of the first step that failed
    auto step = [&](bool done) {
        if (!done && !err) err = errno ? errno : EIO;
        return done;
    };
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    bool ok = step(fd >= 0);
    if (ok && !debugFailPrefix_.empty() && key.rfind(debugFailPrefix_, 0) == 0) {
        errno = ENOSPC;
        ok = step(false);
    }
    if (ok) {
        staged.tmp_ = tmp;  // from here on removed unless committed
        const std::size_t size = staged.size_;
        if (const unsigned delay = debugWriteDelayMs_.load()) {
            ok = step(writeRange(fd, file, 0, size / 2));
            std::this_thread::sleep_for(std::chrono::milliseconds(delay));
            ok = ok && step(writeRange(fd, file, size / 2, size));
        } else {
            ok = step(writeRange(fd, file, 0, size));
        }
        if (options.recomputable) {
            // Its writeback starts now (a hint); commit() fsyncs it after the rename.
            if (ok) ::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);
            staged.fd_ = fd;
        } else {
            ok = ok && step(::fsync(fd) == 0);
            ok = step(::close(fd) == 0) && ok;
        }
    }
    staged.err_ = ok ? 0 : (err ? err : EIO);
    return staged;
}

bool DiskStore::commit(Staged& staged) {
    Staged* const one[] = {&staged};
    return commitAll(one).front();
}

std::vector<bool> DiskStore::commitAll(std::span<Staged* const> batch) {
    std::vector<bool> ok(batch.size(), false);
    std::vector<int> errs(batch.size(), 0);
    auto fail = [&](std::size_t i) {
        ok[i] = false;
        if (!errs[i]) errs[i] = errno ? errno : EIO;
    };
    // Renamed into objects/ in order: whole and durable files (stage() fsynced them), and the
    // recomputable ones, whole in the page cache. A durable value after one that failed is
    // not renamed: it depends on it.
    bool dependencyFailed = false;
    for (std::size_t i = 0; i < batch.size(); ++i) {
        Staged& s = *batch[i];
        if (s.path_.empty()) {  // disabled, or larger than the whole store
            if (!s.recomputable_) dependencyFailed = true;
            continue;
        }
        errs[i] = s.err_;
        if (!s.recomputable_ && dependencyFailed && !errs[i]) errs[i] = ECANCELED;
        ok[i] = errs[i] == 0 && !s.tmp_.empty();
        if (ok[i] && ::rename(s.tmp_.c_str(), s.path_.c_str()) != 0) fail(i);
        if (ok[i]) s.tmp_.clear();  // renamed: no longer a temp file to remove
        if (!ok[i] && !s.recomputable_) dependencyFailed = true;
    }
    // The recomputable ones made durable; one that is not leaves objects/ again.
    for (std::size_t i = 0; i < batch.size(); ++i) {
        Staged& s = *batch[i];
        if (s.fd_ < 0) continue;
        const bool synced = ::fsync(s.fd_) == 0;
        if (!synced && ok[i]) fail(i);
        ::close(s.fd_);
        s.fd_ = -1;
        if (!synced && s.tmp_.empty()) ::unlink(s.path_.c_str());
    }
    // Each folder once, in the batch's order (its errno, 0 when fsynced); objects/ after any
    // folder new in it.
    std::vector<std::pair<fs::path, int>> folders;
    bool newFolder = false;
    for (std::size_t i = 0; i < batch.size(); ++i) {
        if (!ok[i]) continue;
        const fs::path folder = batch[i]->path_.parent_path();
        newFolder = newFolder || batch[i]->newFolder_;
        auto f = std::find_if(folders.begin(), folders.end(),
                              [&](const auto& seen) { return seen.first == folder; });
        if (f == folders.end())
            f = folders.insert(folders.end(),
                               {folder, debugFailFolders_ ? EIO
                                        : fsyncPath(folder) ? 0
                                                            : (errno ? errno : EIO)});
        if (f->second) {
            ok[i] = false;
            errs[i] = f->second;
        }
    }
    if (newFolder) fsyncPath(objects_);
    // A durable value whose folder fsync failed takes those after it out of objects/ again.
    dependencyFailed = false;
    for (std::size_t i = 0; i < batch.size(); ++i) {
        Staged& s = *batch[i];
        if (s.recomputable_ || s.path_.empty()) continue;
        if (dependencyFailed && ok[i]) {
            ::unlink(s.path_.c_str());
            ok[i] = false;
            errs[i] = ECANCELED;
        }
        if (!ok[i]) dependencyFailed = true;
    }

    // A write that works in a batch where another failed proves nothing about the failure
    // (the other file may be the one that does not fit): only the failures are noted.
    const bool batchFailed = std::find(ok.begin(), ok.end(), false) != ok.end();
    std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < batch.size(); ++i) {
        Staged& s = *batch[i];
        if (s.path_.empty()) continue;
        // One left out for a failed dependency is no write failure of its own.
        if (errs[i] != ECANCELED && !(ok[i] && batchFailed)) noteWriteLocked(ok[i], errs[i], s.size_);
        if (ok[i])
            indexLocked(s.path_.filename().string(), s.size_);
        else if (errs[i] != ECANCELED)
            ++writeFailures_;
        s.path_.clear();  // committed: nothing more to store
    }
    return ok;
}

void DiskStore::erase(const std::string& key) {
    if (capacity_ == 0) return;
    const fs::path path = pathFor(key);
    std::error_code ec;
    std::lock_guard lock(mutex_);
    fs::remove(path, ec);
    forgetLocked(path.filename().string());
}

void DiskStore::indexLocked(const std::string& name, std::uint64_t size) {
    if (auto it = index_.find(name); it != index_.end()) forgetLocked(name);
    Entry entry{size, 0};
    auto& stored = index_[name] = entry;
    bytes_ += entry.size;
    touchLocked(name, stored);
    evictLocked(name);
}

void DiskStore::touchLocked(const std::string& name, Entry& entry) {
    if (entry.tick) byAccess_.erase(entry.tick);
    entry.tick = nextTick_++;
    byAccess_[entry.tick] = name;
}

void DiskStore::forgetLocked(const std::string& name) {
    auto it = index_.find(name);
    if (it == index_.end()) return;
    byAccess_.erase(it->second.tick);
    bytes_ -= it->second.size;
    index_.erase(it);
}

void DiskStore::evictLocked(const std::string& keep) {
    while (bytes_ > capacity_ && !byAccess_.empty()) {
        auto oldest = byAccess_.begin();
        std::string name = oldest->second;
        if (name == keep) {
            if (byAccess_.size() == 1) break;
            name = std::next(oldest)->second;
        }
        std::error_code ec;
        fs::remove(objects_ / name.substr(0, 2) / name, ec);
        forgetLocked(name);
        ++evictions_;
    }
}

void DiskStore::noteWriteLocked(bool ok, int err, std::uint64_t size) const {
    if (!ok) {
        // The first failure's error stands; the size is the largest file refused since, so a
        // small write that fails after a large one does not make the store look healthier.
        if (!failedErrno_) {
            failedErrno_ = err ? err : EIO;
            failedSize_ = size;
        } else {
            failedSize_ = std::max(failedSize_, size);
        }
        ++failureSerial_;
        changes_.report(false, std::generic_category().message(failedErrno_));
    } else if (failedErrno_ && size >= failedSize_) {
        failedErrno_ = 0;  // as large a file as the failed ones fits now
        changes_.report(true);
    }
}

bool DiskStore::writable() const {
    if (capacity_ == 0) return false;
    std::string probeName;
    std::uint64_t failedSize = 0, serial = 0;
    {
        std::lock_guard lock(mutex_);
        probeName = "healthz." + std::to_string(::getpid()) + "." + std::to_string(++tempCounter_);
        if (failedErrno_) failedSize = failedSize_;
        serial = failureSerial_;
    }
    const fs::path p = tmp_ / probeName;
    int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return false;
    // After a failed put: reserve as many bytes as it needed (ENOSPC, EFBIG, EDQUOT show up
    // here as they did there); else a tiny write.
    bool ok = failedSize > 0 ? ::posix_fallocate(fd, 0, static_cast<off_t>(failedSize)) == 0
                             : writeAll(fd, "ok");
    if (!debugFailPrefix_.empty() || debugFailFolders_) ok = false;
    ::close(fd);
    ::unlink(p.c_str());
    if (ok && failedSize > 0) {
        std::lock_guard lock(mutex_);
        if (failureSerial_ == serial) {
            failedErrno_ = 0;
            changes_.report(true);
        }
    }
    return ok;
}

DiskStoreStats DiskStore::stats() const {
    std::lock_guard lock(mutex_);
    DiskStoreStats s;
    s.entries = index_.size();
    s.bytes = bytes_;
    s.evictions = evictions_;
    s.corrupt = corrupt_;
    s.writeFailures = writeFailures_;
    s.lastWriteError = failedErrno_ ? std::generic_category().message(failedErrno_) : std::string();
    return s;
}

}  // namespace probe::server
