// Inside libprobe_render.so: the EGL renderer (renderer.cpp), a pool of render threads with
// one GLES context each. Renderer::create reaches it through render_plugin.h.
#pragma once

#include <memory>

#include "probe/render/renderer.h"

namespace probe::render::detail {

// Opens the shared EGL display and starts the threads; never throws, never null.
std::unique_ptr<Renderer> createPoolRenderer(const RendererOptions& options);

}  // namespace probe::render::detail
