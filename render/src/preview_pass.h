// The GL side of one preview: the program of shaders/ (fullscreen.vert + preview.frag), an
// empty VAO for the attribute-less full-screen triangle, render targets reused while the size
// stays, background textures cached by key. Lives on one render thread, context current.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include <GLES3/gl3.h>

#include "probe/render/preview.h"
#include "texture_cache.h"

namespace probe::render::detail {

// A framebuffer with one colour renderbuffer of a fixed format, reallocated on size changes.
class RenderTarget {
public:
    explicit RenderTarget(GLenum format) : format_(format) {}
    ~RenderTarget();
    RenderTarget(const RenderTarget&) = delete;
    RenderTarget& operator=(const RenderTarget&) = delete;
    // Binds the framebuffer at `size` x `size`; "" or why it is incomplete.
    std::string bind(int size);

private:
    GLenum format_;
    GLuint framebuffer_ = 0, colour_ = 0;
    int size_ = 0;
};

class PreviewPass {
public:
    // nullptr with `error` set on failure (shader build, missing float render targets).
    // `fragmentSource`: an assembled fragment stage to use instead of preview.frag (tests draw an
    // oracle shader beside it; uniforms the oracle lacks are skipped by GL).
    static std::unique_ptr<PreviewPass> create(std::size_t textureCapacity, int pngCompression,
                                               std::string& error, const std::string& fragmentSource = {});
    ~PreviewPass();
    PreviewPass(const PreviewPass&) = delete;
    PreviewPass& operator=(const PreviewPass&) = delete;

    // Draws and reads back; PNG encoding included. The request must be valid.
    RenderResult render(const PreviewRequest& request);
    std::size_t textureUploads() const { return textures_.uploads(); }

private:
    struct Uniforms {
        GLint mr, mg, mb, exposureEv, tonemap, background, environment, linearOutput;
        GLint lighting, envStrength, ambient, pointLight, lightPosition, lightIntensity, specular, hardness;
        GLint sun, sunDirection, sunIrradiance;
    };
    PreviewPass(GLuint program, GLuint vao, std::size_t textureCapacity, int pngCompression);
    std::string draw(const PreviewRequest& request);
    void setUniforms(const PreviewRequest& request);

    GLuint program_;
    GLuint vao_;
    Uniforms uniforms_{};
    RenderTarget display_{GL_RGBA8};
    RenderTarget linear_{GL_RGBA32F};
    TextureCache textures_;
    GLint maxSize_ = 0;
    int pngCompression_;
};

}  // namespace probe::render::detail
