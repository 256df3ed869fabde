find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real probes live (beside the project); tests that need them skip with a message
# when the folder is absent.
get_filename_component(PROBE_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

# One folder per area, each with its own CMakeLists.txt.
set(PROBE_TEST_AREAS core document cli server render web speed peers)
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
