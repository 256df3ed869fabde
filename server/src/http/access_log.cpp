#include "http/access_log.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

#include "http/errors.h"

namespace probe::server {
namespace {

std::string isoNow() {
    auto now = std::chrono::system_clock::now();
    std::time_t t = std::chrono::system_clock::to_time_t(now);
    auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()) % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[80];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms.count()));
    return buf;
}

// A query key lower-cased and percent-decoded ('+' as a space), as a server would read it.
std::string normalizedKey(std::string_view key) {
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    std::string out;
    for (std::size_t i = 0; i < key.size(); ++i) {
        char c = key[i];
        if (c == '%' && i + 2 < key.size() && hex(key[i + 1]) >= 0 && hex(key[i + 2]) >= 0) {
            c = char(hex(key[i + 1]) * 16 + hex(key[i + 2]));
            i += 2;
        } else if (c == '+') {
            c = ' ';
        }
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
        out += c;
    }
    return out;
}

bool endsWith(std::string_view s, std::string_view end) {
    return s.size() >= end.size() && s.substr(s.size() - end.size()) == end;
}

}  // namespace

bool isSecretQueryKey(std::string_view rawKey) {
    static constexpr std::string_view kSecretKeys[] = {
        "access_token", "id_token", "refresh_token", "token",     "api_key",   "apikey",
        "api-key",      "key",      "secret",        "client_secret", "password", "passwd",
        "pwd",          "auth",     "authorization", "signature", "sig",       "session",
        "sessionid"};
    const std::string key = normalizedKey(rawKey);
    for (std::string_view k : kSecretKeys)
        if (key == k) return true;
    return endsWith(key, "token") || endsWith(key, "secret") || endsWith(key, "password") ||
           endsWith(key, "_key");
}

std::string redactQuery(std::string_view query) {
    std::string out;
    std::size_t pos = 0;
    while (pos <= query.size()) {
        const std::size_t amp = std::min(query.find('&', pos), query.size());
        const std::string_view pair = query.substr(pos, amp - pos);
        const std::size_t eq = pair.find('=');
        const std::string_view key = pair.substr(0, eq);
        if (eq != std::string_view::npos && isSecretQueryKey(key)) {
            out.append(key).append("=REDACTED");
        } else {
            out.append(pair);
        }
        if (amp < query.size()) out += '&';
        pos = amp + 1;
    }
    return out;
}

void logLine(nlohmann::json line) {
    line["ts"] = isoNow();
    std::string text = dumpJson(line) + "\n";
    std::fwrite(text.data(), 1, text.size(), stderr);
}

}  // namespace probe::server
