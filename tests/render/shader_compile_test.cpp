// Every stage file in shaders/ (read from the folder, so web-only stages are checked too)
// compiles and links under GLSL ES 3.00 after assembly, on this machine's GL.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "egl_display.h"  // render/src: white-box access to the context helpers
#include "gl_context.h"
#include "gl_program.h"
#include "probe/render/shader_sources.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using test::readText;

TEST(ShaderCompile, EveryFragmentStageOfTheFolderLinksWithFullscreenVert) {
    std::string error;
    auto context = detail::GlContext::createCurrent(detail::sharedDisplay(EglPlatform::Auto), error);
    ASSERT_TRUE(context) << error;
    const std::filesystem::path folder(PROBE_SHADER_DIR);
    const std::string common = readText(folder / "common.glsl");
    const std::string vertex = assembleShader(readText(folder / "fullscreen.vert"), common);
    int stages = 0;
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
        if (entry.path().extension() != ".frag") continue;
        ++stages;
        const std::string fragment = assembleShader(readText(entry.path()), common);
        GLuint program = detail::buildProgram(vertex, fragment, error);
        EXPECT_NE(program, 0u) << entry.path().filename() << ": " << error;
        if (program != 0) glDeleteProgram(program);
    }
    EXPECT_GE(stages, 1);
}

TEST(ShaderCompile, ErrorsNameTheirFileByLineDirective) {
    std::string error;
    auto context = detail::GlContext::createCurrent(detail::sharedDisplay(EglPlatform::Auto), error);
    ASSERT_TRUE(context) << error;
    const std::string common = std::string(*shaderFile("common.glsl"));
    const std::string broken = "#version 300 es\nout vec4 c;\nvoid main() { c = undefinedThing; }\n";
    GLuint program = detail::buildProgram(assembledShader("fullscreen.vert"), assembleShader(broken, common), error);
    EXPECT_EQ(program, 0u);
    EXPECT_NE(error.find("0:3"), std::string::npos) << error;  // source 0 (the stage), line 3
}

}  // namespace
}  // namespace probe::render
