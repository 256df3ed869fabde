// Renderer::create: loads libprobe_render.so (render_plugin.h) the first time a renderer is
// made, once per process, and asks it for the renderer. Looked for, in order: the path in the
// environment variable PROBE_RENDER_LIBRARY (only there, when set), beside the executable, in
// the build tree it was built in, then by the dynamic loader's own search (LD_LIBRARY_PATH,
// ld.so.cache). Without the library a renderer is still made: an unavailable one that says
// why, as when EGL has no display.
#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "probe/render/renderer.h"
#include "render_plugin.h"

namespace probe::render {

namespace {

constexpr const char* kLibraryName = "libprobe_render.so";

using VersionFn = int (*)();
using CreateFn = Renderer* (*)(const RendererOptions*);

struct Library {
    CreateFn create = nullptr;
    std::string error;  // why it could not be loaded (then create is null)
};

std::string executableDir() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string() : exe.parent_path().string();
}

// The places to try, in order; a path with no slash is left to the dynamic loader's search.
std::vector<std::string> candidates() {
    if (const char* forced = std::getenv("PROBE_RENDER_LIBRARY"); forced && *forced)
        return {forced};
    std::vector<std::string> out;
    if (const std::string dir = executableDir(); !dir.empty())
        out.push_back(dir + "/" + kLibraryName);
#ifdef PROBE_RENDER_BUILD_PATH
    out.emplace_back(PROBE_RENDER_BUILD_PATH);
#endif
    out.emplace_back(kLibraryName);
    return out;
}

// The library's entry point, or why not. Of several failures the one to report is that of a
// file that exists (its own dependencies missing, a wrong version), else the last.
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
        const auto version = reinterpret_cast<VersionFn>(dlsym(handle, "probe_render_version"));
        const auto create = reinterpret_cast<CreateFn>(dlsym(handle, "probe_render_create"));
        if (!version || !create || version() != detail::kRenderPluginVersion) {
            lib.error = path + ": not a " + kLibraryName + " of this build (interface version " +
                        std::to_string(detail::kRenderPluginVersion) + ")";
            existing = lib.error;
            dlclose(handle);
            continue;
        }
        lib.create = create;
        lib.error.clear();
        return lib;
    }
    if (!existing.empty()) lib.error = existing;
    return lib;
}

const Library& library() {
    static const Library lib = load();  // once per process, thread-safe
    return lib;
}

std::future<RenderResult> ready(RenderResult result) {
    std::promise<RenderResult> promise;
    promise.set_value(std::move(result));
    return promise.get_future();
}

// A renderer that cannot render (EGL disabled, or its library missing): every render answers
// Unavailable with the reason.
class UnavailableRenderer final : public Renderer {
  public:
    explicit UnavailableRenderer(std::string reason) : reason_(std::move(reason)) {}
    bool available() const override { return false; }
    std::string unavailableReason() const override { return reason_; }
    std::string description() const override { return {}; }
    RendererStartup startup() const override { return {}; }
    RendererStats stats() const override {
        RendererStats s;
        s.failed = failed_;
        return s;
    }
    std::future<RenderResult> render(PreviewRequest) override {
        ++failed_;
        return ready(
            RenderResult::failure(RenderStatus::Unavailable, "renderer unavailable: " + reason_));
    }

  private:
    std::string reason_;
    std::atomic<std::size_t> failed_{0};
};

}  // namespace

std::unique_ptr<Renderer> Renderer::create(const RendererOptions& options) {
    // Disabled on purpose: the library is not even opened (no EGL, no Mesa in the process).
    if (options.platform == EglPlatform::None)
        return std::make_unique<UnavailableRenderer>(
            "no EGL display: EGL disabled (platform none)");
    const Library& lib = library();
    if (!lib.create)
        return std::make_unique<UnavailableRenderer>("cannot load " + std::string(kLibraryName) +
                                                     ": " + lib.error);
    return std::unique_ptr<Renderer>(lib.create(&options));
}

}  // namespace probe::render
