// One computation's answers in every format (the probe document and each export), stored as
// one cache entry so that a probe computed once serves `format=...` without computing again.
// Layout: "probe-results 1\n", one "<name> <content-type> <bytes>\n" line per entry, an empty
// line, then the bodies in the same order (names hold no spaces).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace probe::server {

struct BundleEntry {
    std::string name;         // the `format` value: json, threejs, ...
    std::string contentType;  // no newlines
    std::string body;
};

std::string encodeBundle(const std::vector<BundleEntry>& entries);

struct BundleView {
    std::string_view contentType;
    std::string_view body;
};

// The entry called `name`; nullopt when absent or when the bundle is malformed.
std::optional<BundleView> findInBundle(std::string_view bundle, std::string_view name);

}  // namespace probe::server
