#include "gl_program.h"

#include <vector>

namespace probe::render::detail {
namespace {

std::string infoLog(GLuint object, bool isProgram) {
    GLint length = 0;
    if (isProgram) glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
    else glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(length > 1 ? length : 1), '\0');
    if (isProgram) glGetProgramInfoLog(object, GLsizei(log.size()), nullptr, log.data());
    else glGetShaderInfoLog(object, GLsizei(log.size()), nullptr, log.data());
    return log.data();
}

GLuint compile(GLenum stage, const std::string& source, std::string& error) {
    GLuint shader = glCreateShader(stage);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok != GL_TRUE) {
        error = std::string(stage == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                " shader: " + infoLog(shader, false);
        glDeleteShader(shader);
        return 0;
    }
    return shader;
}

}  // namespace

GLuint buildProgram(const std::string& vertexSource, const std::string& fragmentSource,
                    std::string& error) {
    GLuint vertex = compile(GL_VERTEX_SHADER, vertexSource, error);
    if (vertex == 0) return 0;
    GLuint fragment = compile(GL_FRAGMENT_SHADER, fragmentSource, error);
    if (fragment == 0) {
        glDeleteShader(vertex);
        return 0;
    }
    GLuint program = glCreateProgram();
    glAttachShader(program, vertex);
    glAttachShader(program, fragment);
    glLinkProgram(program);
    glDeleteShader(vertex);
    glDeleteShader(fragment);
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
        error = "link: " + infoLog(program, true);
        glDeleteProgram(program);
        return 0;
    }
    return program;
}

std::string glErrors() {
    std::string out;
    for (GLenum code = glGetError(); code != GL_NO_ERROR; code = glGetError()) {
        if (!out.empty()) out += ", ";
        switch (code) {
            case GL_INVALID_ENUM: out += "GL_INVALID_ENUM"; break;
            case GL_INVALID_VALUE: out += "GL_INVALID_VALUE"; break;
            case GL_INVALID_OPERATION: out += "GL_INVALID_OPERATION"; break;
            case GL_INVALID_FRAMEBUFFER_OPERATION: out += "GL_INVALID_FRAMEBUFFER_OPERATION"; break;
            case GL_OUT_OF_MEMORY: out += "GL_OUT_OF_MEMORY"; break;
            default: out += "GL error " + std::to_string(code); break;
        }
        if (out.size() > 200) break;  // a lost context may answer errors forever
    }
    return out;
}

}  // namespace probe::render::detail
