// Renderer::create: loads libprobe_render.so (render_plugin.h) the first time a renderer is
// made, once per process, and asks it for the renderer (found as probe/plugin_library.h says,
// its environment variable PROBE_RENDER_LIBRARY). Without the library a renderer is still made: an unavailable one that says
// why, as when EGL has no display.
#include <atomic>
#include <string>

#include "probe/plugin_library.h"
#include "probe/render/renderer.h"
#include "render_plugin.h"

namespace probe::render {

namespace {

constexpr const char* kLibraryName = "libprobe_render.so";

using CreateFn = Renderer* (*)(const RendererOptions*);

struct Library {
    CreateFn create = nullptr;
    std::string error;  // why it could not be loaded (then create is null)
};

Library load() {
    PluginSpec spec{kLibraryName,
                    "PROBE_RENDER_LIBRARY",
#ifdef PROBE_RENDER_BUILD_PATH
                    PROBE_RENDER_BUILD_PATH,
#else
                    nullptr,
#endif
                    "probe_render_version",
                    detail::kRenderPluginVersion,
                    {"probe_render_create"}};
    const PluginLibrary plugin = openPluginLibrary(spec);
    Library lib;
    lib.error = plugin.error;
    lib.create = reinterpret_cast<CreateFn>(pluginSymbol(plugin, "probe_render_create"));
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
