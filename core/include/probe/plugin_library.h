// The project's own shared libraries that the executables open with dlopen on first use, so
// that their heavy dependencies are not loaded at start: libprobe_oiio.so (OpenImageIO) and
// libprobe_render.so (EGL, GLES). Each is looked for, in order: the path in its environment
// variable (only there, when set), beside the executable, in the build tree it was built in,
// then by the dynamic loader's own search (LD_LIBRARY_PATH, ld.so.cache). A library is taken
// only when it exports every symbol asked for and its version function returns the version of
// this build.
#pragma once

#include <string>
#include <vector>

namespace probe {

struct PluginLibrary {
    void* handle = nullptr;  // null: not loaded, and `error` says why
    std::string error;
};

struct PluginSpec {
    const char* name;           // "libprobe_oiio.so"
    const char* environment;    // "PROBE_OIIO_LIBRARY"
    const char* buildPath;      // the build tree's copy, or null
    const char* versionSymbol;  // int (*)(): must return `version`
    int version;
    std::vector<const char*> symbols;  // the entry points it must export
};

// Of several failures the one reported is that of a file that exists (its own dependencies
// missing, a wrong version), else the last. Never unloaded.
PluginLibrary openPluginLibrary(const PluginSpec& spec);

// A symbol of a loaded library (one of spec.symbols: present).
void* pluginSymbol(const PluginLibrary& library, const char* name);

}  // namespace probe
