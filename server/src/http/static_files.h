// Static files of the web page: `/` is web/index.html, `/shaders/...` comes from shaders/,
// anything else from web/. A path with `..`, `.`, backslashes, NUL or empty segments is
// refused, and the resolved file must lie inside its folder after symlinks are followed.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace probe::server {

struct StaticFile {
    std::filesystem::path path;  // canonical
    std::string contentType;
};

class StaticFiles {
public:
    // root holds web/ and shaders/ (either may be missing: its files answer 404).
    explicit StaticFiles(std::filesystem::path root);

    // The file that `urlPath` (decoded, starting with '/') names, when it is safe and exists.
    std::optional<StaticFile> resolve(const std::string& urlPath) const;
    const std::filesystem::path& root() const { return root_; }
    bool hasPage() const;  // web/index.html exists

    // The first of `candidates` that holds web/ or shaders/; empty when none does.
    static std::filesystem::path findRoot(const std::vector<std::filesystem::path>& candidates);

private:
    std::filesystem::path root_;
};

std::string contentTypeFor(const std::filesystem::path& path);

}  // namespace probe::server
