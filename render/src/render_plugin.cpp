// libprobe_render.so (render_plugin.h): the EGL renderer behind the plugin interface. The only
// code of the project's executables that links libEGL, libGLESv2 and libpng.
#include "render_plugin.h"

#include "pool_renderer.h"

extern "C" int probe_render_version() { return probe::render::detail::kRenderPluginVersion; }

extern "C" probe::render::Renderer* probe_render_create(
    const probe::render::RendererOptions* options) {
    return probe::render::detail::createPoolRenderer(*options).release();
}
