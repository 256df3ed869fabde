# Tests of the preview renderer (real EGL: llvmpipe on a CPU machine, the GPU's driver on one)
# and of resampling. They fail, never skip, when no EGL display can be had.
add_executable(render_tests
  render_test_support.cpp
  shader_sources_test.cpp
  shader_compile_test.cpp
  resample_test.cpp
  preview_test.cpp
  background_test.cpp
  orientation_test.cpp
  renderer_test.cpp
  probe_preview_test.cpp
  lighting_test.cpp
  preview_light_params_test.cpp
  exposure_preview_test.cpp
  gallery_test.cpp
  sun_preview_test.cpp)
# render/src and probe_render_gl: the shader-compile and lighting tests use the context helpers
# directly; everything else goes through Renderer::create, which loads libprobe_render.so as
# the executables do.
target_include_directories(render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/render/src)
target_link_libraries(render_tests PRIVATE probe_render probe_render_gl probe_core OpenImageIO::OpenImageIO
                      nlohmann_json::nlohmann_json GTest::gtest_main Threads::Threads)
# oracle/: the preview shader without lights, drawn beside the current one (lighting_test).
target_compile_definitions(render_tests PRIVATE PROBE_SHARED_DIR="${PROBE_SHARED_DIR}"
                           PROBE_RENDER_ORACLE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/oracle"
                           PROBE_WEB_PROBES_DIR="${CMAKE_SOURCE_DIR}/web/probes"
                           PROBE_LIGHT_PARAMS_FIXTURE="${CMAKE_SOURCE_DIR}/tests/fixtures/preview_light_params.json")
probe_add_gtest(render render_tests LABELS render TIMEOUT 300)
