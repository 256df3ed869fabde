// SHA-256 (OpenSSL EVP) as 64 lower-case hex digits: of bytes, of several byte strings one
// after the other, of a file read in blocks, or of bytes given as they come (Sha256).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace probe {

// SHA-256 taken incrementally: update() with the bytes in their order, then hex(), which also
// starts the hasher again, empty. The same digest as sha256Hex of the bytes joined.
class Sha256 {
  public:
    Sha256();
    ~Sha256();
    Sha256(Sha256&&) noexcept;
    Sha256& operator=(Sha256&&) noexcept;
    void update(std::string_view bytes);
    std::string hex();

  private:
    struct Context;
    std::unique_ptr<Context> context_;
};

// Lower-case hex SHA-256 of the bytes.
std::string sha256Hex(std::string_view bytes);
// The same of the concatenation of `parts`, hashed part by part (nothing is copied).
std::string sha256Hex(std::span<const std::string_view> parts);
// The same of a file's bytes, read in blocks (bounded memory). Throws Error(Undecodable,
// "unreadable") when the file cannot be read.
std::string sha256HexOfFile(const std::string& path);

}  // namespace probe
