// The EGL display of the process, one per platform, opened once and never terminated
// (contexts of several Renderer objects share it; eglTerminate would pull it from under them).
#pragma once

#include <string>

#include <EGL/egl.h>

#include "probe/render/renderer.h"

namespace probe::render::detail {

struct EglDisplay {
    EGLDisplay display = EGL_NO_DISPLAY;
    std::string platform;  // "device" or "surfaceless"
    std::string vendor;    // EGL_VENDOR
    std::string error;     // why no display could be had (display is EGL_NO_DISPLAY)
    double openMs = 0.0;   // time the first open took
    bool surfacelessContext = false;  // EGL_KHR_surfaceless_context: no pbuffer needed
};

// Thread-safe; the first call per platform opens, later calls return the same display.
// Auto: device first, surfaceless second.
const EglDisplay& sharedDisplay(EglPlatform platform);

// "EGL_BAD_ALLOC" etc. for eglGetError() codes.
std::string eglErrorName(EGLint code);

}  // namespace probe::render::detail
