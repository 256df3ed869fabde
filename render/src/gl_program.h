// Compiling and linking a GLSL ES program from assembled sources; errors as strings.
#pragma once

#include <string>

#include <GLES3/gl3.h>

namespace probe::render::detail {

// 0 with `error` set (the info log) on failure.
GLuint buildProgram(const std::string& vertexSource, const std::string& fragmentSource,
                    std::string& error);

// "GL_INVALID_OPERATION" etc.; "" for GL_NO_ERROR. Drains every pending error.
std::string glErrors();

}  // namespace probe::render::detail
