# Stability and speed-path tests of the fast projection (core/src/projection*.cpp, stream.cpp,
# error_model.cpp, window.cpp): extreme dynamic range, tiny images, layout edges, thread-count
# independence, streaming of a 16384 x 8192 probe, tolerance mode on the real probes.
add_executable(speed_stability_test stability_test.cpp)
target_link_libraries(speed_stability_test PRIVATE probe_core OpenImageIO::OpenImageIO GTest::gtest_main)
target_compile_definitions(speed_stability_test PRIVATE PROBE_SHARED_DIR="${PROBE_SHARED_DIR}")
gtest_discover_tests(speed_stability_test TEST_PREFIX "speed." DISCOVERY_TIMEOUT 120
                     PROPERTIES LABELS "sanitize" TIMEOUT 300)

# The 16384 x 8192 streamed probe: ~20 s in a release build, too slow under sanitizers.
add_executable(speed_stream_test stream_test.cpp)
target_link_libraries(speed_stream_test PRIVATE probe_core OpenImageIO::OpenImageIO GTest::gtest_main)
gtest_discover_tests(speed_stream_test TEST_PREFIX "speed." DISCOVERY_TIMEOUT 120
                     PROPERTIES TIMEOUT 300)
