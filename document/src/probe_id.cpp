#include "probe/probe_id.h"

#include "probe/sha256.h"

namespace probe {

std::string probeId(std::span<const std::string_view> parts) { return sha256Hex(parts); }

std::string probeIdOfFile(const std::string& path) { return sha256HexOfFile(path); }

}  // namespace probe
