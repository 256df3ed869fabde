#include "http/static_files.h"

#include <algorithm>
#include <map>

namespace probe::server {
namespace fs = std::filesystem;
namespace {

// Splits "/a/b/c" into segments; nullopt when any segment is unsafe.
std::optional<std::vector<std::string>> safeSegments(const std::string& urlPath) {
    if (urlPath.empty() || urlPath[0] != '/') return std::nullopt;
    std::vector<std::string> out;
    std::size_t start = 1;
    while (start <= urlPath.size()) {
        std::size_t end = urlPath.find('/', start);
        if (end == std::string::npos) end = urlPath.size();
        std::string seg = urlPath.substr(start, end - start);
        bool last = end == urlPath.size();
        if (seg.empty()) {
            if (!last) return std::nullopt;  // "//" inside the path
        } else {
            if (seg == "." || seg == ".." || seg.find('\\') != std::string::npos ||
                seg.find('\0') != std::string::npos || seg.find(':') != std::string::npos)
                return std::nullopt;
            out.push_back(seg);
        }
        start = end + 1;
    }
    return out;
}

bool inside(const fs::path& base, const fs::path& p) {
    auto b = base.begin(), e = base.end();
    auto q = p.begin();
    for (; b != e; ++b, ++q)
        if (q == p.end() || *q != *b) return false;
    return true;
}

}  // namespace

StaticFiles::StaticFiles(fs::path root) : root_(std::move(root)) {}

std::optional<StaticFile> StaticFiles::resolve(const std::string& urlPath) const {
    if (root_.empty()) return std::nullopt;
    auto segments = safeSegments(urlPath);
    if (!segments) return std::nullopt;
    fs::path folder = root_ / "web";
    std::size_t first = 0;
    if (!segments->empty() && (*segments)[0] == "shaders") {
        folder = root_ / "shaders";
        first = 1;
    }
    std::error_code ec;
    fs::path base = fs::canonical(folder, ec);
    if (ec) return std::nullopt;
    fs::path p = base;
    for (std::size_t i = first; i < segments->size(); ++i) p /= (*segments)[i];
    if (fs::is_directory(p, ec)) p /= "index.html";
    fs::path real = fs::canonical(p, ec);
    if (ec || !inside(base, real) || !fs::is_regular_file(real, ec)) return std::nullopt;
    return StaticFile{real, contentTypeFor(real)};
}

bool StaticFiles::hasPage() const {
    std::error_code ec;
    return !root_.empty() && fs::is_regular_file(root_ / "web" / "index.html", ec);
}

fs::path StaticFiles::findRoot(const std::vector<fs::path>& candidates) {
    for (const auto& c : candidates) {
        std::error_code ec;
        if (c.empty()) continue;
        if (fs::is_directory(c / "web", ec) || fs::is_directory(c / "shaders", ec))
            return fs::weakly_canonical(c, ec);
    }
    return {};
}

std::string contentTypeFor(const fs::path& path) {
    static const std::map<std::string, std::string> types = {
        {".html", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"},
        {".mjs", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"},
        {".json", "application/json"},
        {".map", "application/json"},
        {".glsl", "text/plain; charset=utf-8"},
        {".vert", "text/plain; charset=utf-8"},
        {".frag", "text/plain; charset=utf-8"},
        {".txt", "text/plain; charset=utf-8"},
        {".md", "text/plain; charset=utf-8"},
        {".svg", "image/svg+xml"},
        {".png", "image/png"},
        {".jpg", "image/jpeg"},
        {".ico", "image/x-icon"},
        {".hdr", "image/vnd.radiance"},
        {".exr", "image/x-exr"},
        {".wasm", "application/wasm"},
    };
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    auto it = types.find(ext);
    return it == types.end() ? "application/octet-stream" : it->second;
}

}  // namespace probe::server
