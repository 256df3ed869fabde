#include "http/access_log.h"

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

}  // namespace

void logLine(nlohmann::json line) {
    line["ts"] = isoNow();
    std::string text = dumpJson(line) + "\n";
    std::fwrite(text.data(), 1, text.size(), stderr);
}

}  // namespace probe::server
