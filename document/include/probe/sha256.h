// SHA-256 (OpenSSL EVP) as 64 lower-case hex digits: of bytes, of several byte strings one
// after the other, or of a file read in blocks.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace probe {

// Lower-case hex SHA-256 of the bytes.
std::string sha256Hex(std::string_view bytes);
// The same of the concatenation of `parts`, hashed part by part (nothing is copied).
std::string sha256Hex(std::span<const std::string_view> parts);
// The same of a file's bytes, read in blocks (bounded memory). Throws Error(Undecodable,
// "unreadable") when the file cannot be read.
std::string sha256HexOfFile(const std::string& path);

}  // namespace probe
