// A file's bytes, and the span the decoders take.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace probe_test {

using Bytes = std::vector<std::uint8_t>;

inline std::span<const std::uint8_t> span(const Bytes& b) { return {b.data(), b.size()}; }

}  // namespace probe_test
