// The interface of libprobe_render.so, the project's library around EGL, GLES and libpng. The
// executables do not link those (Mesa's driver and LLVM come with them: ~70 MiB and ~100 ms
// at eglInitialize); Renderer::create opens this library with dlopen the first time a
// renderer is made (render_library.cpp), so a process that renders nothing never loads it.
// Both sides are built by this project with one compiler and standard library, so the
// interface is the C++ Renderer class itself, reached through two extern "C" entry points and
// checked by a version number.
#pragma once

#include "probe/render/renderer.h"

namespace probe::render::detail {

// Bumped whenever renderer.h or preview.h changes: a library of another version is refused.
inline constexpr int kRenderPluginVersion = 1;

}  // namespace probe::render::detail

// The entry points (resolved with dlsym by these names).
extern "C" {
// kRenderPluginVersion of the library.
__attribute__((visibility("default"))) int probe_render_version();
// A renderer made with `options` (owned by the caller, deleted through Renderer's virtual
// destructor); never null, never throws (failures are an unavailable renderer).
__attribute__((visibility("default"))) probe::render::Renderer* probe_render_create(
    const probe::render::RendererOptions* options);
}
