# probe_render: headless preview rendering over EGL + GLES 3 (no HTTP). Shaders come from
# ../shaders, embedded into a generated .cpp at build time.
pkg_check_modules(PROBE_GLES REQUIRED IMPORTED_TARGET GLOBAL egl glesv2)
# Previews are written as PNG with libpng (Debian libpng-dev; OpenImageIO writes PNG with it).
find_package(PNG REQUIRED)

set(PROBE_SHADER_DIR ${CMAKE_SOURCE_DIR}/shaders)
set(PROBE_SHADER_FILES
  ${PROBE_SHADER_DIR}/common.glsl
  ${PROBE_SHADER_DIR}/fullscreen.vert
  ${PROBE_SHADER_DIR}/preview.frag)
set(PROBE_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${PROBE_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} "-DSOURCES=${PROBE_SHADER_FILES}" -DOUTPUT=${PROBE_SHADER_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${PROBE_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders/ into embedded_shaders.cpp"
  VERBATIM)

# What a preview request is and how its answer looks (preview.cpp: validation, RenderResult):
# compiled once, position-independent, for both the front library and libprobe_render.so.
add_library(probe_render_request OBJECT src/preview.cpp)
target_include_directories(probe_render_request PUBLIC include PRIVATE src
  $<TARGET_PROPERTY:probe_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(probe_render_request PUBLIC glm::glm)
set_target_properties(probe_render_request PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# The EGL/GLES renderer itself (the render-thread pool, contexts, shaders, PNG encoding). It
# uses core's headers only (Image, msSince), so it links no probe_core. Position-independent:
# it is the body of libprobe_render.so; the white-box tests link it directly.
add_library(probe_render_gl STATIC
  src/egl_display.cpp
  src/gl_context.cpp
  src/gl_program.cpp
  src/png_encode.cpp
  src/preview_pass.cpp
  src/renderer.cpp
  src/shader_sources.cpp
  src/texture_cache.cpp
  ${PROBE_SHADER_CPP})
target_include_directories(probe_render_gl PUBLIC include src
  $<TARGET_PROPERTY:probe_core,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(probe_render_gl
  PUBLIC glm::glm PkgConfig::PROBE_GLES probe_render_request
  PRIVATE PNG::PNG Threads::Threads)
set_target_properties(probe_render_gl PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

# libprobe_render.so: the renderer behind Renderer::create (src/render_plugin.h), opened with
# dlopen the first time a renderer is created (src/render_library.cpp), so that no executable
# links libEGL, libGLESv2 or libpng and a process that renders nothing never loads Mesa.
# Built beside the executables (bin/), where they look for it first; the build tree's path is
# their second place. Only its two entry points are exported (the rest is hidden, so nothing
# of it binds to, or is bound by, a copy of the same code in the process).
add_library(probe_render_plugin MODULE src/render_plugin.cpp)
target_link_libraries(probe_render_plugin PRIVATE probe_render_gl)
set_target_properties(probe_render_plugin PROPERTIES
  OUTPUT_NAME probe_render
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Every symbol resolved when it is linked, not at dlopen (the sanitizers' runtime is the
# executable's, so not there).
if(NOT PROBE_SANITIZE)
  target_link_options(probe_render_plugin PRIVATE -Wl,--no-undefined)
endif()

# The front every executable links: preview parameters, requests, environments, and
# Renderer::create, which loads libprobe_render.so. No EGL, no GLES, no libpng.
add_library(probe_render
  src/probe_preview.cpp
  src/render_library.cpp)
target_include_directories(probe_render PUBLIC include PRIVATE src)
target_link_libraries(probe_render
  PUBLIC probe_core glm::glm probe_render_request
  PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(probe_render PRIVATE
  PROBE_RENDER_BUILD_PATH="$<TARGET_FILE:probe_render_plugin>")
# Whatever links probe_render finds the library built.
add_dependencies(probe_render probe_render_plugin)
# The shader folder, for tools that want the files themselves (the web page serves them).
target_compile_definitions(probe_render INTERFACE PROBE_SHADER_DIR="${PROBE_SHADER_DIR}")
