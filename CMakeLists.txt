cmake_minimum_required(VERSION 3.25)
project(probe_lighting LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(PROBE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# The sanitizer pass of script/test builds only the library, the CLI and their tests.
option(PROBE_SANITIZER_SUBSET "Build only core, document, render (for probe-sh), cli and their tests" OFF)
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# Unity builds (script/build turns them on: a fresh build in about half the CPU time, the
# headers parsed once per batch of files rather than once per file). GCC's subobject-linkage
# warning is about headers; in a unity file every .cpp after the first counts as one.
# Batches of 16 files: every target here but core holds fewer, so each is compiled as one file.
set(CMAKE_UNITY_BUILD_BATCH_SIZE 16)
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-subobject-linkage)
endif()
# libFuzzer targets (clang): the library instrumented for coverage, fuzzers in tests/fuzz.
option(PROBE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(PROBE_FUZZ)
  set(PROBE_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(PROBE_SANITIZE)
  # -O1 -g1: quick to compile, line numbers in reports (script/test's budget is tight on 2 cores).
  add_compile_options(-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenImageIO 2.4 CONFIG REQUIRED)
# Debian's exported target names a missing /usr/include/opencv4 (see ENVIRONMENT.md).
foreach(_p INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(_v OpenImageIO::OpenImageIO ${_p})
  if(_v)
    list(FILTER _v EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${_p} "${_v}")
  endif()
endforeach()
# OpenEXR's own library (Debian libopenexr-dev, the one OpenImageIO reads .exr with): core reads
# common OpenEXR files with it directly (core/src/openexr.h).
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(Threads REQUIRED)

enable_testing()

# One target per top-level folder; a folder joins the build once it has a CMakeLists.txt.
# The sanitizer subset and the fuzzers may share one build (script/test does): it then holds
# the union of both sets of folders.
set(PROBE_FOLDERS core document render cli server bench tests)
if(PROBE_SANITIZER_SUBSET OR PROBE_FUZZ)
  set(PROBE_FOLDERS core document)
  if(PROBE_SANITIZER_SUBSET)
    list(APPEND PROBE_FOLDERS render cli)
  endif()
  if(PROBE_FUZZ)
    list(APPEND PROBE_FOLDERS server)
  endif()
  list(APPEND PROBE_FOLDERS tests)
endif()
foreach(dir ${PROBE_FOLDERS})
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
