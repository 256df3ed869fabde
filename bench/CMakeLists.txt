# Benchmarks: separate executables, never part of the test run.
if(TARGET probe_render)
  add_executable(render-bench render_bench.cpp)
  target_link_libraries(render-bench PRIVATE probe_render probe_core)
endif()
