# Benchmarks: separate executables, never part of the test run.
# The machine each table names (CPU model).
add_library(probe_bench_machine STATIC machine.cpp)
target_include_directories(probe_bench_machine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

if(TARGET probe_render)
  add_executable(render-bench render_bench.cpp)
  target_link_libraries(render-bench PRIVATE probe_render probe_core probe_bench_machine)
endif()

# projection-bench: projection throughput, error against time, decode and memory (docs/performance.md).
add_executable(projection-bench projection_bench.cpp tolerance_rows.cpp)
target_link_libraries(projection-bench PRIVATE probe_core OpenImageIO::OpenImageIO probe_bench_machine)

# The per-pixel trigonometric loop, the baseline of projection-bench and peers-bench.
add_library(probe_bench_seed_loop STATIC seed_loop.cpp)
target_include_directories(probe_bench_seed_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(probe_bench_seed_loop PUBLIC probe_core)
target_link_libraries(projection-bench PRIVATE probe_bench_seed_loop)

# peers-bench: our side of bench/peers (speed against error beside three.js and Babylon.js):
# synthetic probes with exact coefficients, the double-precision oracle of tests/core/support,
# and our library's timings from file bytes. probe_core_test_support comes from tests/core,
# which every build with bench/ has (the target resolves when CMake generates).
add_executable(peers-bench peers_bench.cpp peer_probes.cpp rgbe_writer.cpp)
target_link_libraries(peers-bench PRIVATE probe_bench_seed_loop probe_core_test_support probe_core
                      nlohmann_json::nlohmann_json)

# decode-bench: bytes in to document out per format, and the Radiance decode alone
# (docs/performance.md). stb_image (Debian libstb-dev) is measured when present.
add_executable(decode-bench decode_bench.cpp)
target_link_libraries(decode-bench PRIVATE probe_document probe_core OpenImageIO::OpenImageIO
                      probe_bench_machine)
get_filename_component(PROBE_BENCH_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(decode-bench PRIVATE PROBE_SHARED_DIR="${PROBE_BENCH_SHARED_DIR}")
find_path(PROBE_STB_INCLUDE stb/stb_image.h)
find_library(PROBE_STB_LIBRARY stb)
if(PROBE_STB_INCLUDE AND PROBE_STB_LIBRARY)
  target_compile_definitions(decode-bench PRIVATE PROBE_HAVE_STB=1)
  target_include_directories(decode-bench SYSTEM PRIVATE ${PROBE_STB_INCLUDE})
  target_link_libraries(decode-bench PRIVATE ${PROBE_STB_LIBRARY})
endif()

# request-bench: uploads through real probe-server processes over loopback HTTP, per format,
# uncached and cached, the server's stages and the client's wall time (docs/performance.md).
find_package(ZLIB REQUIRED)
add_executable(request-bench request_bench.cpp)
target_link_libraries(request-bench PRIVATE probe_core nlohmann_json::nlohmann_json ZLIB::ZLIB
                      probe_bench_machine)
target_compile_definitions(request-bench PRIVATE PROBE_SHARED_DIR="${PROBE_BENCH_SHARED_DIR}")
add_dependencies(request-bench probe-server)

# pipeline-dump: every result's numbers as hexadecimal floats, for every input and option set,
# so that two builds' dumps can be compared with cmp (a refactor of the pipeline keeps the bits).
add_executable(pipeline-dump pipeline_dump.cpp)
target_link_libraries(pipeline-dump PRIVATE probe_core_test_support probe_core
                      OpenImageIO::OpenImageIO)
