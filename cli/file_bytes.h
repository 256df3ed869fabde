// A file's bytes in one buffer of their size that is not zero-filled first: the read writes
// every byte of it at once (zero-filling a 1.4 MB probe first cost ~8% of probe-sh's run).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <memory>
#include <string_view>

namespace probe::cli {

class FileBytes {
public:
    FileBytes() = default;
    // `size` bytes, their values unset.
    explicit FileBytes(std::size_t size)
        : data_(new char[std::max<std::size_t>(size, 1)]), size_(size),
          capacity_(std::max<std::size_t>(size, 1)) {}
    explicit FileBytes(std::string_view bytes) : FileBytes(bytes.size()) {
        if (!bytes.empty()) std::memcpy(data_.get(), bytes.data(), bytes.size());
    }

    char* data() { return data_.get(); }
    const char* data() const { return data_.get(); }
    std::size_t size() const { return size_; }
    // To `size` bytes, the first min(size, size()) kept; new ones unset.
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
    std::unique_ptr<char[]> data_;
    std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace probe::cli
