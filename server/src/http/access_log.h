// The server's log: one JSON line per event on stderr (start, stop, errors, and with
// --access-log on one line per request), each written with a single call so that lines from
// several threads never interleave.
#pragma once

#include <nlohmann/json.hpp>

namespace probe::server {

// Adds "ts" (UTC, milliseconds) and writes the line.
void logLine(nlohmann::json line);

}  // namespace probe::server
