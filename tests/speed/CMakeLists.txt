# Numerics of the fast projection's speed path (float lanes, SIMD kernels, threads): extreme
# dynamic range, float overflow, all-zero images, thread-count independence, four-lane kernels.
# What each core concept does is tested beside it, in tests/core.
add_executable(speed_stability_test stability_test.cpp)
target_link_libraries(speed_stability_test PRIVATE probe_core_test_support probe_core GTest::gtest_main)
probe_add_gtest(speed.stability speed_stability_test LABELS sanitize TIMEOUT 300)

