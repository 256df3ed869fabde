find_package(GTest REQUIRED)
include(GoogleTest)

# Where the real probes live (beside the project); tests that need them skip with a message
# when the folder is absent.
get_filename_component(PROBE_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

# One folder per area, each with its own CMakeLists.txt.
foreach(area core document cli server render web)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
