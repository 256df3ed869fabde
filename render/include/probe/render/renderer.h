// The headless preview renderer: one EGL display for the process (EGL_EXT_platform_device
// first, EGL_MESA_platform_surfaceless second), a small pool of render threads each owning one
// GLES 3 context made once and reused, jobs through a queue, results through std::future.
// Failures are values: a renderer without a display reports available() == false and every
// render() answers RenderStatus::Unavailable. The renderer lives in libprobe_render.so, opened
// by the first create() (render_library.cpp); without it create() gives such an unavailable
// renderer, its reason "cannot load libprobe_render.so: <why>".
//
//   auto renderer = probe::render::Renderer::create({.threads = 2});
//   if (!renderer->available()) log(renderer->unavailableReason());
//   probe::render::PreviewRequest request{.matrices = result.matrices, .size = 256};
//   probe::render::RenderResult image = renderer->render(std::move(request)).get();
//   if (image.ok()) write(image.png);
#pragma once

#include <cstddef>
#include <future>
#include <memory>
#include <string>

#include "probe/render/preview.h"

namespace probe::render {

// Which EGL platform to open: auto tries the device platform (EGL_EXT_platform_device, what
// NVIDIA's driver offers; Mesa offers its software device there too), then Mesa's surfaceless
// platform. None opens nothing (a renderer that is unavailable on purpose).
enum class EglPlatform { Auto, Device, Surfaceless, None };

struct RendererOptions {
    EglPlatform platform = EglPlatform::Auto;
    int threads = 2;              // render threads, one GLES context each (1..64)
    std::size_t maxQueued = 64;   // render() answers Overloaded beyond this many waiting jobs
    std::size_t texturesPerContext = 4;  // background textures kept per context (LRU)
    // zlib level of the PNGs, 0..9: 1 encodes a 1024 preview in about 33 ms (250 KB) on
    // llvmpipe's 2-core machine, 6 (libpng's default) in 74 ms (145 KB).
    int pngCompression = 1;
};

struct RendererStartup {
    double displayMs = 0.0;  // eglGetPlatformDisplay + eglInitialize (0 when already open)
    double contextMs = 0.0;  // slowest thread: context creation, make current, shader build
    double totalMs = 0.0;    // create() as a whole
};

struct RendererStats {
    int contexts = 0;               // live GLES contexts (one per render thread)
    std::size_t rendered = 0;       // jobs that ended Ok
    std::size_t failed = 0;         // jobs that ended otherwise (any status but Ok)
    std::size_t queued = 0;         // jobs waiting now
    std::size_t textureUploads = 0; // background textures uploaded (cache misses)
};

class Renderer {
public:
    // Never throws and never returns null; check available(). The first call per process
    // loads libprobe_render.so (not with EglPlatform::None, which loads nothing).
    static std::unique_ptr<Renderer> create(const RendererOptions& options = {});
    static std::unique_ptr<Renderer> create(int threads) {
        RendererOptions options;
        options.threads = threads;
        return create(options);
    }
    virtual ~Renderer() = default;

    virtual bool available() const = 0;
    virtual std::string unavailableReason() const = 0;  // empty when available
    // "GL_RENDERER | GL_VERSION | EGL platform", e.g.
    // "llvmpipe (LLVM 15.0.6, 256 bits) | OpenGL ES 3.2 Mesa 22.3.6 | device".
    virtual std::string description() const = 0;
    virtual RendererStartup startup() const = 0;
    virtual RendererStats stats() const = 0;

    // Queues a render; the future is always valid and never holds an exception.
    virtual std::future<RenderResult> render(PreviewRequest request) = 0;
    // render(request).get().
    RenderResult renderNow(PreviewRequest request) { return render(std::move(request)).get(); }
};

}  // namespace probe::render
