// The embedded shaders are the files of shaders/, and assembly follows shaders/README.md.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "probe/render/shader_sources.h"

namespace probe::render {
namespace {

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(ShaderSources, EmbeddedFilesEqualTheFolder) {
    for (const char* name : {"common.glsl", "fullscreen.vert", "preview.frag"}) {
        auto embedded = shaderFile(name);
        ASSERT_TRUE(embedded.has_value()) << name;
        EXPECT_EQ(std::string(*embedded), readFile(std::string(PROBE_SHADER_DIR) + "/" + name)) << name;
    }
    EXPECT_FALSE(shaderFile("missing.frag").has_value());
}

TEST(ShaderSources, StagesStartWithTheVersionLineAndCommonHasNone) {
    EXPECT_EQ(shaderFile("fullscreen.vert")->substr(0, 16), "#version 300 es\n");
    EXPECT_EQ(shaderFile("preview.frag")->substr(0, 16), "#version 300 es\n");
    const std::string_view common = *shaderFile("common.glsl");
    EXPECT_NE(common.substr(0, 8), "#version");
    EXPECT_EQ(common.find("\n#version"), std::string_view::npos);
}

TEST(ShaderSources, CommonGoesRightAfterTheFirstLine) {
    EXPECT_EQ(assembleShader("#version 300 es\nvoid main() {}\n", "float f;"),
              "#version 300 es\n#line 1 1\nfloat f;\n#line 2 0\nvoid main() {}\n");
    EXPECT_THROW(assembledShader("missing.frag"), std::out_of_range);
}

}  // namespace
}  // namespace probe::render
