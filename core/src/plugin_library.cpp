// Opening the project's plugin libraries (plugin_library.h).
#include "probe/plugin_library.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

namespace probe {

namespace {

std::string executableDir() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string() : exe.parent_path().string();
}

// The places to try, in order; a path with no slash is left to the dynamic loader's search.
std::vector<std::string> candidates(const PluginSpec& spec) {
    if (const char* forced = std::getenv(spec.environment); forced && *forced) return {forced};
    std::vector<std::string> out;
    if (const std::string dir = executableDir(); !dir.empty()) out.push_back(dir + "/" + spec.name);
    if (spec.buildPath) out.emplace_back(spec.buildPath);
    out.emplace_back(spec.name);
    return out;
}

bool exportsAll(void* handle, const PluginSpec& spec) {
    using VersionFn = int (*)();
    const auto version = reinterpret_cast<VersionFn>(dlsym(handle, spec.versionSymbol));
    if (!version || version() != spec.version) return false;
    for (const char* symbol : spec.symbols)
        if (!dlsym(handle, symbol)) return false;
    return true;
}

}  // namespace

PluginLibrary openPluginLibrary(const PluginSpec& spec) {
    PluginLibrary lib;
    std::string existing;
    for (const std::string& path : candidates(spec)) {
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* why = dlerror();
            lib.error = why ? why : path + ": cannot be loaded";
            std::error_code ec;
            if (path.find('/') != std::string::npos && std::filesystem::exists(path, ec))
                existing = lib.error;
            continue;
        }
        if (!exportsAll(handle, spec)) {
            lib.error = path + ": not a " + spec.name + " of this build (interface version " +
                        std::to_string(spec.version) + ")";
            existing = lib.error;
            dlclose(handle);
            continue;
        }
        lib.handle = handle;
        lib.error.clear();
        return lib;
    }
    if (!existing.empty()) lib.error = existing;
    return lib;
}

void* pluginSymbol(const PluginLibrary& library, const char* name) {
    return library.handle ? dlsym(library.handle, name) : nullptr;
}

}  // namespace probe
