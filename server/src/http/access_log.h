// The server's log: one JSON line per event on stderr (start, stop, errors, and with
// --access-log on one line per request), each written with a single call so that lines from
// several threads never interleave.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace probe::server {

// Adds "ts" (UTC, milliseconds) and writes the line.
void logLine(nlohmann::json line);

// A request's query string as the access log writes it: the value of each token-like key
// (isSecretQueryKey) replaced by "REDACTED", everything else as sent. Request headers, and so
// Authorization, are never logged.
std::string redactQuery(std::string_view query);

// Keys whose values are secrets, compared without case and after percent-decoding:
// access_token, id_token, refresh_token, token, api_key, apikey, api-key, key, secret,
// client_secret, password, passwd, pwd, auth, authorization, signature, sig, session,
// sessionid, and any key ending in "token", "secret", "password" or "_key".
bool isSecretQueryKey(std::string_view key);

}  // namespace probe::server
