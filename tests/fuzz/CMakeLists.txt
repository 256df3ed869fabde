# libFuzzer targets (clang only; script/fuzz and script/test build them in build-fuzz/ with
# -DPROBE_FUZZ=ON). Each takes bytes and must never crash, leak or hit undefined behaviour.
foreach(target decode layout params faces exports)
  add_executable(fuzz-${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz-${target} PRIVATE probe_document probe_core)
  target_compile_options(fuzz-${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz-${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# Raw HTTP through the server library (connection, limits, httplib, routes, multipart).
add_executable(fuzz-http fuzz_http.cpp)
target_link_libraries(fuzz-http PRIVATE probe_server_lib)
target_compile_options(fuzz-http PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz-http PRIVATE -fsanitize=fuzzer)
