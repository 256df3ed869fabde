// Loading libprobe_oiio.so on first use (oiio_library.h).
#include "oiio_library.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "probe/error.h"

namespace probe::detail {

namespace {

constexpr const char* kLibraryName = "libprobe_oiio.so";

using VersionFn = int (*)();
using OpenMemoryFn = OiioImage* (*)(const std::uint8_t*, std::size_t, const char*, const char*,
                                    std::string*);
using OpenFileFn = OiioImage* (*)(const char*, std::string*);

struct Library {
    OpenMemoryFn openMemory = nullptr;
    OpenFileFn openFile = nullptr;
    std::string error;  // why it could not be loaded (then the functions are null)
};

std::string executableDir() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string() : exe.parent_path().string();
}

// The places to try, in order; a path with no slash is left to the dynamic loader's search.
std::vector<std::string> candidates() {
    if (const char* forced = std::getenv("PROBE_OIIO_LIBRARY"); forced && *forced)
        return {forced};
    std::vector<std::string> out;
    if (const std::string dir = executableDir(); !dir.empty())
        out.push_back(dir + "/" + kLibraryName);
#ifdef PROBE_OIIO_BUILD_PATH
    out.emplace_back(PROBE_OIIO_BUILD_PATH);
#endif
    out.emplace_back(kLibraryName);
    return out;
}

// The library's entry points, or why not. Of several failures the one to report is that of
// a file that exists (its own dependencies missing, a wrong version), else the last.
Library load() {
    Library lib;
    std::string existing;
    for (const std::string& path : candidates()) {
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* why = dlerror();
            lib.error = why ? why : path + ": cannot be loaded";
            std::error_code ec;
            if (path.find('/') != std::string::npos && std::filesystem::exists(path, ec))
                existing = lib.error;
            continue;
        }
        const auto version = reinterpret_cast<VersionFn>(dlsym(handle, "probe_oiio_version"));
        const auto openMemory =
            reinterpret_cast<OpenMemoryFn>(dlsym(handle, "probe_oiio_open_memory"));
        const auto openFile = reinterpret_cast<OpenFileFn>(dlsym(handle, "probe_oiio_open_file"));
        if (!version || !openMemory || !openFile || version() != kOiioPluginVersion) {
            lib.error = path + ": not a " + kLibraryName + " of this build (interface version " +
                        std::to_string(kOiioPluginVersion) + ")";
            existing = lib.error;
            dlclose(handle);
            continue;
        }
        lib.openMemory = openMemory;
        lib.openFile = openFile;
        lib.error.clear();
        return lib;
    }
    if (!existing.empty()) lib.error = existing;
    return lib;
}

const Library& library(const std::string& what) {
    static const Library lib = load();  // once per process, thread-safe
    if (!lib.openMemory)
        throw Error(ErrorKind::Undecodable, "unsupported_media",
                    "this build cannot read " + what + ": " + lib.error);
    return lib;
}

}  // namespace

std::unique_ptr<OiioImage> openOiioMemory(std::span<const std::uint8_t> bytes, const char* format,
                                          const std::string& name, const std::string& what,
                                          std::string& error) {
    const Library& lib = library(what);
    return std::unique_ptr<OiioImage>(
        lib.openMemory(bytes.data(), bytes.size(), format, name.c_str(), &error));
}

std::unique_ptr<OiioImage> openOiioFile(const std::string& path, const std::string& what,
                                        std::string& error) {
    const Library& lib = library(what);
    return std::unique_ptr<OiioImage>(lib.openFile(path.c_str(), &error));
}

}  // namespace probe::detail
