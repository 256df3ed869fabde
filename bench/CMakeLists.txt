# Benchmarks: separate executables, never part of the test run.
if(TARGET probe_render)
  add_executable(render-bench render_bench.cpp)
  target_link_libraries(render-bench PRIVATE probe_render probe_core)
endif()

# projection-bench: projection throughput, error against time, decode and memory (docs/performance.md).
add_executable(projection-bench projection_bench.cpp)
target_link_libraries(projection-bench PRIVATE probe_core OpenImageIO::OpenImageIO)
