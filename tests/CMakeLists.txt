find_package(GTest REQUIRED)

# The test programs' own code is compiled without optimisation, in the Release and the
# sanitizer builds (tests/core excepted: its tests compute): the libraries under test keep their
# -O3 (-O1 under the sanitizers). The tests' sources are front-end heavy (GoogleTest,
# nlohmann-json, httplib) and do little work themselves.
add_compile_options(-O0)

# Where the real probes live (beside the project); tests that need them skip with a message
# when the folder is absent.
get_filename_component(PROBE_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

# One CTest test per GoogleTest program, not one per case: every process start loads
# OpenImageIO's ~260 shared libraries (about 0.25 s of symbol lookup in a release build, 0.45 s
# under sanitizers): with a process per case that was ~80 s of the 256 s the Release cases took.
# run_gtest.sh reports a program with skipped cases as skipped, never as passed; the program's
# output names every case.
#   probe_add_gtest(<test name> <target> [TIMEOUT s] [COST s] [LABELS l...])
# COST is the test's measured seconds, so that CTest starts the long ones first.
function(probe_add_gtest name target)
  cmake_parse_arguments(arg "" "TIMEOUT;COST" "LABELS" ${ARGN})
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 600)
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/run_gtest.sh $<TARGET_FILE:${target}>)
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${arg_TIMEOUT})
  if(arg_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${arg_LABELS}")
  endif()
  if(arg_COST)
    set_tests_properties(${name} PROPERTIES COST ${arg_COST})
  endif()
endfunction()

# One folder per area, each with its own CMakeLists.txt.
set(PROBE_TEST_AREAS core document cli server render web speed peers docs)
if(PROBE_SANITIZER_SUBSET OR PROBE_FUZZ)
  set(PROBE_TEST_AREAS)
  if(PROBE_SANITIZER_SUBSET)
    list(APPEND PROBE_TEST_AREAS core document cli speed)
  endif()
  if(PROBE_FUZZ)
    list(APPEND PROBE_TEST_AREAS fuzz)
  endif()
endif()
foreach(area ${PROBE_TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
