// One GLES 3 context, created and made current on the calling thread (eglBindAPI is per
// thread), released and destroyed on the same thread by the destructor.
#pragma once

#include <memory>
#include <string>

#include <EGL/egl.h>

#include "egl_display.h"

namespace probe::render::detail {

class GlContext {
public:
    // nullptr with `error` set on failure.
    static std::unique_ptr<GlContext> createCurrent(const EglDisplay& display, std::string& error);
    ~GlContext();
    GlContext(const GlContext&) = delete;
    GlContext& operator=(const GlContext&) = delete;

    std::string renderer() const;  // GL_RENDERER
    std::string version() const;   // GL_VERSION

private:
    GlContext(EGLDisplay display, EGLContext context, EGLSurface surface)
        : display_(display), context_(context), surface_(surface) {}
    EGLDisplay display_;
    EGLContext context_;
    EGLSurface surface_;  // 1x1 pbuffer where EGL_KHR_surfaceless_context is missing
};

}  // namespace probe::render::detail
