// The GLSL ES 3.00 sources of shaders/, embedded at build time, and the one way to assemble
// a stage: common.glsl goes right after the stage's first line (`#version 300 es`), exactly as
// the web page does it (shaders/README.md).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace probe::render {

// The file's text as it is in shaders/ ("common.glsl", "fullscreen.vert", "preview.frag");
// nullopt for unknown names.
std::optional<std::string_view> shaderFile(std::string_view name);

// firstLine(stage) + "#line 1 1\n" + common + "\n#line 2 0\n" + rest(stage): compile errors
// name source 0 (the stage file) or 1 (common.glsl) with their own line numbers.
std::string assembleShader(std::string_view stage, std::string_view common);

// assembleShader(shaderFile(name), shaderFile("common.glsl")); throws std::out_of_range for
// unknown names.
std::string assembledShader(std::string_view name);

}  // namespace probe::render
