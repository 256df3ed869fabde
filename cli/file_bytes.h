// A file's bytes in one buffer of their size: a regular file mapped read-only (no copy: reading
// a 1.6 MB probe into fresh memory cost ~5 ms of page faults and copying here, its mapping
// ~0.5 ms), anything else read into a buffer that is not zero-filled first (the read writes
// every byte of it at once).
//
// A mapped file that another process truncates while it is read ends this process with SIGBUS,
// as in every tool that maps its input (ripgrep, git's packs): probe-sh reads files that are
// not being rewritten under it.
#pragma once

#include <sys/mman.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <string_view>
#include <utility>

namespace probe::cli {

class FileBytes {
  public:
    FileBytes() = default;
    // `size` bytes, their values unset.
    explicit FileBytes(std::size_t size)
        : data_(new char[std::max<std::size_t>(size, 1)]),
          size_(size),
          capacity_(std::max<std::size_t>(size, 1)) {}
    explicit FileBytes(std::string_view bytes) : FileBytes(bytes.size()) {
        if (!bytes.empty()) std::memcpy(data_.get(), bytes.data(), bytes.size());
    }
    // The first `size` bytes of the open file `fd` mapped read-only, or nothing (empty()) where
    // the system cannot map them (size 0, a file system without mappings).
    static FileBytes mapped(int fd, std::size_t size) {
        FileBytes out;
        if (size == 0) return out;
        void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (p == MAP_FAILED) return out;
        out.mapping_ = static_cast<const char*>(p);
        out.size_ = size;
        return out;
    }
    FileBytes(FileBytes&& other) noexcept { *this = std::move(other); }
    FileBytes& operator=(FileBytes&& other) noexcept {
        if (this != &other) {
            unmap();
            data_ = std::move(other.data_);
            mapping_ = std::exchange(other.mapping_, nullptr);
            size_ = std::exchange(other.size_, 0);
            capacity_ = std::exchange(other.capacity_, 0);
        }
        return *this;
    }
    ~FileBytes() { unmap(); }

    bool empty() const { return size_ == 0; }
    // Writable only when read into a buffer (not mapped).
    char* data() { return data_.get(); }
    const char* data() const { return mapping_ ? mapping_ : data_.get(); }
    std::size_t size() const { return size_; }
    // To `size` bytes, the first min(size, size()) kept; new ones unset (a read buffer only).
    void resize(std::size_t size) {
        if (size > capacity_) {
            FileBytes bigger(size);
            if (size_ > 0) std::memcpy(bigger.data(), data(), size_);
            bigger.size_ = size_;
            *this = std::move(bigger);
        }
        size_ = size;
    }
    operator std::string_view() const { return {data(), size_}; }

  private:
    void unmap() {
        if (mapping_) ::munmap(const_cast<char*>(mapping_), size_);
        mapping_ = nullptr;
    }

    std::unique_ptr<char[]> data_;
    const char* mapping_ = nullptr;
    std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace probe::cli
