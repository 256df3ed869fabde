#include "storage/result_bundle.h"

#include <charconv>

namespace probe::server {
namespace {
constexpr std::string_view kBundleMagic = "probe-results 1\n";
}

std::string encodeBundle(const std::vector<BundleEntry>& entries) {
    std::string out(kBundleMagic);
    for (const auto& e : entries)
        out += e.name + " " + e.contentType + " " + std::to_string(e.body.size()) + "\n";
    out += "\n";
    for (const auto& e : entries) out += e.body;
    return out;
}

std::optional<BundleView> findInBundle(std::string_view bundle, std::string_view name) {
    if (bundle.substr(0, kBundleMagic.size()) != kBundleMagic) return std::nullopt;
    std::string_view rest = bundle.substr(kBundleMagic.size());
    const std::size_t headerEnd = rest.find("\n\n");
    if (headerEnd == std::string_view::npos) return std::nullopt;
    std::string_view header = rest.substr(0, headerEnd + 1);
    std::string_view bodies = rest.substr(headerEnd + 2);
    std::size_t offset = 0;
    std::optional<BundleView> found;
    while (!header.empty()) {
        const std::size_t eol = header.find('\n');
        std::string_view line = header.substr(0, eol);
        header.remove_prefix(eol + 1);
        const std::size_t s1 = line.find(' ');
        const std::size_t s2 = line.rfind(' ');  // the content type may hold spaces
        if (s1 == std::string_view::npos || s2 <= s1) return std::nullopt;
        std::size_t size = 0;
        std::string_view digits = line.substr(s2 + 1);
        auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), size);
        if (ec != std::errc() || ptr != digits.data() + digits.size()) return std::nullopt;
        if (size > bodies.size() - offset) return std::nullopt;
        if (line.substr(0, s1) == name)
            found = BundleView{line.substr(s1 + 1, s2 - s1 - 1), bodies.substr(offset, size)};
        offset += size;
    }
    if (offset != bodies.size()) return std::nullopt;
    return found;
}

}  // namespace probe::server
