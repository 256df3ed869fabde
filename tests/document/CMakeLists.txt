# Tests of the document library: the exports' serialisation (exports_format.h; the exports
# themselves, core/exports.h, are tested in tests/core). Not in the sanitizer build: the two
# slowest files of that build to compile (~40 s each under clang's ASan), for output that
# fuzz-exports serialises under the same sanitizers from arbitrary input.
if(NOT PROBE_SANITIZER_SUBSET)
  add_executable(document_export_tests
    exports_format_test.cpp
    params_test.cpp
    sun_exports_test.cpp
  )
  # probe_core_test_support: support/export_support.h, the probes the export tests share.
  target_link_libraries(document_export_tests PRIVATE probe_document probe_core
                        probe_core_test_support GTest::gtest_main)
  probe_add_gtest(document.export document_export_tests)
endif()

# SHA-256 as hex and the probe id rule (document/sha256.h, probe_id.h).
add_executable(document_probe_id_tests probe_id_test.cpp)
target_link_libraries(document_probe_id_tests PRIVATE probe_document probe_core GTest::gtest_main)
probe_add_gtest(document.probe_id document_probe_id_tests LABELS sanitize)

# The GLSL export compiled by the Khronos reference front end, when it is installed
# (Debian: glslang-tools); skipped (exit 77) otherwise.
add_test(NAME document.export.glsl_compiles
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/glsl_compiles.sh $<TARGET_FILE:probe-sh> ${CMAKE_CURRENT_BINARY_DIR}/glsl)
set_tests_properties(document.export.glsl_compiles PROPERTIES SKIP_RETURN_CODE 77)

# parseProbeDocument, the inverse of probeDocument.
add_executable(document_parse_tests parse_probe_document_test.cpp)
target_link_libraries(document_parse_tests PRIVATE probe_document probe_core GTest::gtest_main)
probe_add_gtest(document.parse document_parse_tests LABELS sanitize)
