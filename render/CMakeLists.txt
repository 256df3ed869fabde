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

add_library(probe_render
  src/egl_display.cpp
  src/gl_context.cpp
  src/gl_program.cpp
  src/png_encode.cpp
  src/preview.cpp
  src/preview_pass.cpp
  src/probe_preview.cpp
  src/renderer.cpp
  src/shader_sources.cpp
  src/texture_cache.cpp
  ${PROBE_SHADER_CPP})
target_include_directories(probe_render PUBLIC include PRIVATE src)
target_link_libraries(probe_render
  PUBLIC probe_core glm::glm
  PRIVATE PkgConfig::PROBE_GLES PNG::PNG Threads::Threads)
# The shader folder, for tools that want the files themselves (the web page serves them).
target_compile_definitions(probe_render INTERFACE PROBE_SHADER_DIR="${PROBE_SHADER_DIR}")
