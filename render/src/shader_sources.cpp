#include "probe/render/shader_sources.h"

#include <stdexcept>
#include <utility>

namespace probe::render {

namespace detail {
// Written by embed_shaders.cmake from the files of shaders/.
extern const std::pair<std::string_view, std::string_view> kShaderFiles[];
extern const int kShaderFileCount;
}  // namespace detail

std::optional<std::string_view> shaderFile(std::string_view name) {
    for (int i = 0; i < detail::kShaderFileCount; ++i) {
        if (detail::kShaderFiles[i].first == name) return detail::kShaderFiles[i].second;
    }
    return std::nullopt;
}

std::string assembleShader(std::string_view stage, std::string_view common) {
    std::size_t end = stage.find('\n');
    std::string_view first = stage.substr(0, end);
    std::string_view rest = end == std::string_view::npos ? std::string_view() : stage.substr(end + 1);
    std::string out;
    out.reserve(stage.size() + common.size() + 32);
    out.append(first).append("\n#line 1 1\n").append(common);
    out.append("\n#line 2 0\n").append(rest);
    return out;
}

std::string assembledShader(std::string_view name) {
    std::optional<std::string_view> stage = shaderFile(name);
    std::optional<std::string_view> common = shaderFile("common.glsl");
    if (!stage || !common) throw std::out_of_range("no embedded shader " + std::string(name));
    return assembleShader(*stage, *common);
}

}  // namespace probe::render
