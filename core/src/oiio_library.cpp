// Loading libprobe_oiio.so on first use (oiio_library.h).
#include "oiio_library.h"

#include <string>

#include "probe/error.h"
#include "probe/plugin_library.h"

namespace probe::detail {

namespace {

constexpr const char* kLibraryName = "libprobe_oiio.so";

using OpenMemoryFn = OiioImage* (*)(const std::uint8_t*, std::size_t, const char*, const char*,
                                    std::string*);
using OpenFileFn = OiioImage* (*)(const char*, std::string*);

struct Library {
    OpenMemoryFn openMemory = nullptr;
    OpenFileFn openFile = nullptr;
    std::string error;  // why it could not be loaded (then the functions are null)
};

Library load() {
    PluginSpec spec{kLibraryName,
                    "PROBE_OIIO_LIBRARY",
#ifdef PROBE_OIIO_BUILD_PATH
                    PROBE_OIIO_BUILD_PATH,
#else
                    nullptr,
#endif
                    "probe_oiio_version",
                    kOiioPluginVersion,
                    {"probe_oiio_open_memory", "probe_oiio_open_file"}};
    const PluginLibrary plugin = openPluginLibrary(spec);
    Library lib;
    lib.error = plugin.error;
    lib.openMemory = reinterpret_cast<OpenMemoryFn>(pluginSymbol(plugin, "probe_oiio_open_memory"));
    lib.openFile = reinterpret_cast<OpenFileFn>(pluginSymbol(plugin, "probe_oiio_open_file"));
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
