# Tests of probe_core: one file per concept of the core. Every test carries the label
# `sanitize`, so script/test runs them again under AddressSanitizer + UBSan.

# Independent oracles (SH from its textbook construction, layout geometry written again from
# layout.h, quadrature, analytic environments): compiled once, shared by the test programs.
add_library(probe_core_test_support STATIC support/reference.cpp)
target_include_directories(probe_core_test_support PUBLIC support)
target_link_libraries(probe_core_test_support PUBLIC probe_core glm::glm)
target_compile_definitions(probe_core_test_support PUBLIC PROBE_SHARED_DIR="${PROBE_SHARED_DIR}")

set(PROBE_CORE_TESTS sh sh_rotation sun layout projection projection_tables projector irradiance decode paper_table
    exposure resample window error_model exports)
foreach(name ${PROBE_CORE_TESTS})
  add_executable(core_${name}_test ${name}_test.cpp)
  target_link_libraries(core_${name}_test PRIVATE probe_core_test_support probe_core
                        OpenImageIO::OpenImageIO GTest::gtest_main)
  probe_add_gtest(core.${name} core_${name}_test LABELS sanitize)
endforeach()
# The longest under the sanitizers (~50, 20 and 20 s), started first there.
set_tests_properties(core.projection PROPERTIES COST 20)
set_tests_properties(core.sun core.error_model PROPERTIES COST 10)

# stream.h: a 16384 x 8192 probe streamed while it decodes (~20 s in a release build, too slow
# under sanitizers, so neither labelled nor built there).
if(NOT PROBE_SANITIZER_SUBSET)
  add_executable(core_stream_test stream_test.cpp)
  target_link_libraries(core_stream_test PRIVATE probe_core OpenImageIO::OpenImageIO GTest::gtest_main)
  probe_add_gtest(core.stream core_stream_test TIMEOUT 300 COST 25)
endif()

# Our Radiance reader against OpenImageIO: it reads the reader's private header (core/src).
add_executable(core_radiance_test radiance_test.cpp)
target_include_directories(core_radiance_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(core_radiance_test PRIVATE PROBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(core_radiance_test PRIVATE probe_core_test_support probe_core GTest::gtest_main)
probe_add_gtest(core.radiance core_radiance_test LABELS sanitize COST 15)

# Our OpenEXR reader against OpenImageIO: it reads the reader's private headers (core/src) and
# writes its test files with OpenEXR's own writer.
add_executable(core_openexr_test openexr_test.cpp)
target_include_directories(core_openexr_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(core_openexr_test PRIVATE PROBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(core_openexr_test PRIVATE probe_core_test_support probe_core
                      OpenImageIO::OpenImageIO OpenEXR::OpenEXR GTest::gtest_main)
probe_add_gtest(core.openexr core_openexr_test LABELS sanitize COST 10)
