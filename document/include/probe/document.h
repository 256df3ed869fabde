// The probe document of the public contract (DESIGN.md), as JSON:
// id, layout, layout_guessed, width, height, order, frame, coefficients, irradiance, matrices,
// stats, timings_ms.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "probe/probe.h"

namespace probe {

nlohmann::json probeDocument(const ProbeResult& result, const std::string& id);

// {"error": {"code": ..., "message": ...}}
nlohmann::json errorDocument(const std::string& code, const std::string& message);

// Lower-case hex SHA-256 (OpenSSL EVP) of the bytes: the probe id.
std::string sha256Hex(std::string_view bytes);
// The same of a file's bytes, read in blocks (bounded memory). Throws Error(Undecodable,
// "unreadable") when the file cannot be read.
std::string sha256HexOfFile(const std::string& path);

}  // namespace probe
