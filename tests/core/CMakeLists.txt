# Tests of probe_core: one file per concept of the core. Every test carries the label
# `sanitize`, so script/test runs them again under AddressSanitizer + UBSan.

# The core's tests and their oracles do real work (images of up to 16384 x 8192, integrals over
# many directions): not at the other test folders' -O0 (they would run two to four times
# longer), at -O1 in a Release build (-O3 compiles slower for no gain here), at the sanitizer
# build's own -O1 there.
get_directory_property(_options COMPILE_OPTIONS)
list(REMOVE_ITEM _options -O0)
set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_options}")
add_compile_options($<$<CONFIG:Release>:-O1>)

# Independent oracles (SH from its textbook construction, layout geometry written again from
# layout.h, quadrature, analytic environments): compiled once, shared by the test programs.
add_library(probe_core_test_support STATIC support/reference.cpp)
target_include_directories(probe_core_test_support PUBLIC support)
target_link_libraries(probe_core_test_support PUBLIC probe_core glm::glm)
target_compile_definitions(probe_core_test_support PUBLIC PROBE_SHARED_DIR="${PROBE_SHARED_DIR}")

# One program for the core's test files (one file per concept), run as three CTest shards
# (GoogleTest's GTEST_TOTAL_SHARDS: every case runs in exactly one shard) so that CTest still
# runs them on every core. One program instead of seventeen: each of its files would otherwise
# compile GoogleTest and the core's headers again and link once more (about 90 s of CPU in the
# two builds of script/test).
set(PROBE_CORE_TESTS sh sh_rotation sun layout projection projection_tables texel_integral projector irradiance
    decode paper_table exposure resample window error_model model_choice exports radiance openexr)
# The PFM reader's tests (pfm.h).
list(APPEND PROBE_CORE_TESTS pfm)
# A request's `precision` on every path of analyzeProbe.
list(APPEND PROBE_CORE_TESTS request_precision)
# The one pipeline: the luminance scan, sun=1 and model=auto from every reader, six faces.
list(APPEND PROBE_CORE_TESTS pipeline)
list(TRANSFORM PROBE_CORE_TESTS APPEND _test.cpp OUTPUT_VARIABLE _core_test_sources)
add_executable(core_tests ${_core_test_sources})
# The Radiance and OpenEXR readers' tests read their private headers (core/src) and write test
# files with OpenEXR's own writer; OpenImageIO is the readers' oracle.
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(core_tests PRIVATE PROBE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(core_tests PRIVATE probe_core_test_support probe_core
                      OpenImageIO::OpenImageIO OpenEXR::OpenEXR GTest::gtest_main)
set(_core_shards 3)
math(EXPR _last_shard "${_core_shards} - 1")
# Under the sanitizers, the cases whose time goes into the test support's reference integration
# of every texel (pure arithmetic on vectors, 5-10x slower there: ~7 of script/test's minutes)
# are left to the Release run; the projection code they check runs under the sanitizers in the
# other projection cases (single texels, tiny and odd images, every layout against the oracle).
# The corrupt file's 120 decodes through OpenImageIO (a race between threads, which the
# sanitizers do not look for: 28 s there, 1 s here) are left to the Release run as well.
set(_core_filter "")
if(PROBE_SANITIZER_SUBSET)
  set(_core_filter ";GTEST_FILTER=-TexelIntegral.*:Projection.FastPathEqualsTheOracleAtTinyAndOddSizes:ProjectionTables.PoleRowsCubeSeamsAndDiscRims:PaperTable.GraceAngularMapAgreesWithTheCubeAndTheTable:Radiance.ACorruptFileIsRefusedWithOpenImageIOsWordsOnEveryThreadCount")
endif()
foreach(shard RANGE ${_last_shard})
  math(EXPR _n "${shard} + 1")
  probe_add_gtest(core.${_n}of${_core_shards} core_tests LABELS sanitize COST 20)
  set_tests_properties(core.${_n}of${_core_shards} PROPERTIES
    ENVIRONMENT "GTEST_TOTAL_SHARDS=${_core_shards};GTEST_SHARD_INDEX=${shard}${_core_filter}")
endforeach()

# stream.h: a 16384 x 8192 probe streamed while it decodes (~20 s in a release build, too slow
# under sanitizers, so neither labelled nor built there).
if(NOT PROBE_SANITIZER_SUBSET)
  add_executable(core_stream_test stream_test.cpp)
  target_link_libraries(core_stream_test PRIVATE probe_core OpenImageIO::OpenImageIO GTest::gtest_main)
  probe_add_gtest(core.stream core_stream_test TIMEOUT 300 COST 25)
endif()
