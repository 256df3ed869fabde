#include "gl_context.h"

#include <GLES3/gl3.h>

namespace probe::render::detail {
namespace {

std::string glString(GLenum name) {
    const GLubyte* text = glGetString(name);
    return text ? reinterpret_cast<const char*>(text) : "";
}

std::string failure(const char* what) { return std::string(what) + " failed (" + eglErrorName(eglGetError()) + ")"; }

}  // namespace

std::unique_ptr<GlContext> GlContext::createCurrent(const EglDisplay& egl, std::string& error) {
    if (egl.display == EGL_NO_DISPLAY) {
        error = egl.error;
        return nullptr;
    }
    if (!eglBindAPI(EGL_OPENGL_ES_API)) {
        error = failure("eglBindAPI(EGL_OPENGL_ES_API)");
        return nullptr;
    }
    const EGLint configAttributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                       EGL_OPENGL_ES3_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (!eglChooseConfig(egl.display, configAttributes, &config, 1, &configs) || configs < 1) {
        error = "no EGL config with EGL_PBUFFER_BIT and EGL_OPENGL_ES3_BIT";
        return nullptr;
    }
    const EGLint contextAttributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                        EGL_NONE};
    EGLContext context = eglCreateContext(egl.display, config, EGL_NO_CONTEXT, contextAttributes);
    if (context == EGL_NO_CONTEXT) {
        error = failure("eglCreateContext (GLES 3.0)");
        return nullptr;
    }
    EGLSurface surface = EGL_NO_SURFACE;
    if (!egl.surfacelessContext) {
        const EGLint pbufferAttributes[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        surface = eglCreatePbufferSurface(egl.display, config, pbufferAttributes);
        if (surface == EGL_NO_SURFACE) {
            error = failure("eglCreatePbufferSurface");
            eglDestroyContext(egl.display, context);
            return nullptr;
        }
    }
    if (!eglMakeCurrent(egl.display, surface, surface, context)) {
        error = failure("eglMakeCurrent");
        if (surface != EGL_NO_SURFACE) eglDestroySurface(egl.display, surface);
        eglDestroyContext(egl.display, context);
        return nullptr;
    }
    return std::unique_ptr<GlContext>(new GlContext(egl.display, context, surface));
}

GlContext::~GlContext() {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
    eglDestroyContext(display_, context_);
    eglReleaseThread();
}

std::string GlContext::renderer() const { return glString(GL_RENDERER); }
std::string GlContext::version() const { return glString(GL_VERSION); }

}  // namespace probe::render::detail
