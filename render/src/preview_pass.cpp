#include "preview_pass.h"

#include <algorithm>
#include <chrono>

#include <glm/gtc/type_ptr.hpp>

#include "gl_program.h"
#include "png_encode.h"
#include "probe/render/shader_sources.h"
#include "probe/elapsed.h"

namespace probe::render::detail {
namespace {

void setMatrix(GLint location, const glm::dmat4& m) {
    glm::mat4 single(m);
    glUniformMatrix4fv(location, 1, GL_FALSE, glm::value_ptr(single));  // column-major, like glm
}

void setVector(GLint location, const glm::dvec3& v) { glUniform3f(location, float(v.x), float(v.y), float(v.z)); }

// Reverses the order of the rows (of `row` floats each) in place.
void flipRows(std::vector<float>& pixels, std::size_t row) {
    const std::size_t rows = pixels.size() / row;
    if (rows < 2) return;
    for (std::size_t top = 0, bottom = rows - 1; top < bottom; ++top, --bottom) {
        std::swap_ranges(pixels.begin() + std::ptrdiff_t(top * row), pixels.begin() + std::ptrdiff_t((top + 1) * row),
                         pixels.begin() + std::ptrdiff_t(bottom * row));
    }
}

bool hasGlExtension(const char* name) {
    GLint count = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint i = 0; i < count; ++i) {
        const GLubyte* extension = glGetStringi(GL_EXTENSIONS, GLuint(i));
        if (extension && std::string_view(reinterpret_cast<const char*>(extension)) == name) return true;
    }
    return false;
}

// RGBA32F colour attachments: core in GLES 3.2, EXT_color_buffer_float before.
bool floatTargetsRenderable() {
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    return major > 3 || (major == 3 && minor >= 2) || hasGlExtension("GL_EXT_color_buffer_float");
}

}  // namespace

RenderTarget::~RenderTarget() {
    if (colour_ != 0) glDeleteRenderbuffers(1, &colour_);
    if (framebuffer_ != 0) glDeleteFramebuffers(1, &framebuffer_);
}

std::string RenderTarget::bind(int size) {
    if (framebuffer_ == 0) {
        glGenFramebuffers(1, &framebuffer_);
        glGenRenderbuffers(1, &colour_);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    if (size != size_) {
        glBindRenderbuffer(GL_RENDERBUFFER, colour_);
        glRenderbufferStorage(GL_RENDERBUFFER, format_, size, size);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
        size_ = size;
    }
    GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        size_ = 0;
        return "framebuffer incomplete (status " + std::to_string(status) + ")";
    }
    return "";
}

std::unique_ptr<PreviewPass> PreviewPass::create(std::size_t textureCapacity, int pngCompression,
                                                 std::string& error, const std::string& fragmentSource) {
    if (!floatTargetsRenderable()) {
        error = "float render targets unsupported (GLES < 3.2 without GL_EXT_color_buffer_float)";
        return nullptr;
    }
    GLuint program = buildProgram(assembledShader("fullscreen.vert"),
                                  fragmentSource.empty() ? assembledShader("preview.frag") : fragmentSource,
                                  error);
    if (program == 0) return nullptr;
    GLuint vao = 0;
    glGenVertexArrays(1, &vao);  // the full-screen triangle has no attributes, but needs a VAO
    auto pass = std::unique_ptr<PreviewPass>(new PreviewPass(program, vao, textureCapacity, pngCompression));
    if (std::string errors = glErrors(); !errors.empty()) {
        error = "GL setup: " + errors;
        return nullptr;
    }
    return pass;
}

PreviewPass::PreviewPass(GLuint program, GLuint vao, std::size_t textureCapacity, int pngCompression)
    : program_(program), vao_(vao), textures_(textureCapacity), pngCompression_(pngCompression) {
    uniforms_ = Uniforms{glGetUniformLocation(program, "uMr"),
                         glGetUniformLocation(program, "uMg"),
                         glGetUniformLocation(program, "uMb"),
                         glGetUniformLocation(program, "uExposureEv"),
                         glGetUniformLocation(program, "uTonemap"),
                         glGetUniformLocation(program, "uBackground"),
                         glGetUniformLocation(program, "uEnvironment"),
                         glGetUniformLocation(program, "uLinearOutput"),
                         glGetUniformLocation(program, "uLighting"),
                         glGetUniformLocation(program, "uEnvStrength"),
                         glGetUniformLocation(program, "uAmbient"),
                         glGetUniformLocation(program, "uPointLight"),
                         glGetUniformLocation(program, "uLightPosition"),
                         glGetUniformLocation(program, "uLightIntensity"),
                         glGetUniformLocation(program, "uSpecular"),
                         glGetUniformLocation(program, "uHardness"),
                         glGetUniformLocation(program, "uSun"),
                         glGetUniformLocation(program, "uSunDirection"),
                         glGetUniformLocation(program, "uSunIrradiance")};
    GLint viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, viewport);
    GLint renderbuffer = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &renderbuffer);
    maxSize_ = std::min({viewport[0], viewport[1], renderbuffer});
}

PreviewPass::~PreviewPass() {
    glDeleteVertexArrays(1, &vao_);
    glDeleteProgram(program_);
}

void PreviewPass::setUniforms(const PreviewRequest& request) {
    setMatrix(uniforms_.mr, request.matrices.r);
    setMatrix(uniforms_.mg, request.matrices.g);
    setMatrix(uniforms_.mb, request.matrices.b);
    glUniform1f(uniforms_.exposureEv, float(request.exposureEv));
    glUniform1i(uniforms_.tonemap, request.tonemap == Tonemap::Aces ? 1 : 0);
    glUniform1i(uniforms_.background, request.background ? 1 : 0);
    glUniform1i(uniforms_.environment, 0);
    glUniform1i(uniforms_.linearOutput, request.output == Output::LinearFloat ? 1 : 0);
    // The lights: all of them are set every time (a context's program outlives a request).
    const PreviewLighting& lighting = request.lighting;
    glUniform1i(uniforms_.lighting, lighting.on() ? 1 : 0);
    glUniform1f(uniforms_.envStrength, float(lighting.envStrength));
    setVector(uniforms_.ambient, lighting.ambient);
    glUniform1i(uniforms_.pointLight, lighting.pointLight ? 1 : 0);
    setVector(uniforms_.lightPosition, lighting.light.position);
    setVector(uniforms_.lightIntensity, lighting.light.intensity);
    setVector(uniforms_.specular, lighting.light.specular);
    glUniform1f(uniforms_.hardness, float(lighting.light.hardness));
    glUniform1i(uniforms_.sun, request.sun ? 1 : 0);
    if (request.sun) {
        setVector(uniforms_.sunDirection, request.sun->direction);
        setVector(uniforms_.sunIrradiance, request.sun->irradiance);
    }
}

std::string PreviewPass::draw(const PreviewRequest& request) {
    if (request.size > maxSize_) {
        return "size " + std::to_string(request.size) + " exceeds this GL's limit " +
               std::to_string(maxSize_);
    }
    RenderTarget& target = request.output == Output::LinearFloat ? linear_ : display_;
    if (std::string error = target.bind(request.size); !error.empty()) return error;
    glUseProgram(program_);
    setUniforms(request);
    glActiveTexture(GL_TEXTURE0);
    GLuint environment = 0;
    if (request.background) environment = textures_.texture(request.backgroundKey, *request.backgroundEquirect);
    glBindTexture(GL_TEXTURE_2D, environment);
    glViewport(0, 0, request.size, request.size);
    glDisable(GL_BLEND);
    glDisable(GL_DEPTH_TEST);
    glBindVertexArray(vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    return glErrors();
}

RenderResult PreviewPass::render(const PreviewRequest& request) {
    auto start = std::chrono::steady_clock::now();
    RenderResult result;
    if (std::string error = draw(request); !error.empty()) {
        return RenderResult::failure(RenderStatus::Failed, "draw: " + error);
    }
    const std::size_t pixels = std::size_t(request.size) * std::size_t(request.size);
    std::vector<std::uint8_t> bytes;
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    if (request.output == Output::LinearFloat) {
        result.rgba.resize(pixels * 4);
        glReadPixels(0, 0, request.size, request.size, GL_RGBA, GL_FLOAT, result.rgba.data());
        flipRows(result.rgba, std::size_t(request.size) * 4);  // GL rows are bottom-up
    } else {
        bytes.resize(pixels * 4);
        glReadPixels(0, 0, request.size, request.size, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
    }
    if (std::string error = glErrors(); !error.empty()) {
        return RenderResult::failure(RenderStatus::Failed, "readback: " + error);
    }
    result.timings.drawMs = msSince(start);
    if (request.output == Output::Png) {
        auto encodeStart = std::chrono::steady_clock::now();
        std::string error;
        if (!encodePngBottomUp(bytes.data(), request.size, request.size, pngCompression_, result.png, error)) {
            return RenderResult::failure(RenderStatus::Failed, error);
        }
        result.timings.encodeMs = msSince(encodeStart);
    }
    result.status = RenderStatus::Ok;
    result.width = result.height = request.size;
    return result;
}

}  // namespace probe::render::detail
