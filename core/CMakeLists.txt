# probe_core: decoding, layouts, projection and derived forms. No HTTP, no GL, no JSON.
add_library(probe_core
  src/decode.cpp
  src/layout.cpp
  src/frame.cpp
  src/sh.cpp
  src/coefficients.cpp
  src/irradiance.cpp
  src/sh_rotation.cpp
  src/sun.cpp
  src/luminance_scan.cpp
  src/exports.cpp
  src/projector.cpp
  src/projection_kernels.cpp
  src/chunk_sums.cpp
  src/radiance.cpp
  src/radiance_decode.cpp
  src/row_blocks.cpp
  src/block_analysis.cpp
  src/image_sources.cpp
  src/openexr.cpp
  src/openexr_blocks.cpp
  src/projection_tables.cpp
  src/table_cache.cpp
  src/error_model.cpp
  src/row_solid_angles.cpp
  src/model_choice.cpp
  src/window.cpp
  src/stream.cpp
  src/probe.cpp
  src/derive.cpp
  src/exposure.cpp
  src/quadrature.cpp
  src/texel_basis.cpp
  src/pfm.cpp
  src/oiio_library.cpp
  src/plugin_library.cpp
)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/resample.cpp)
  target_sources(probe_core PRIVATE src/resample.cpp)
endif()
target_include_directories(probe_core PUBLIC include)
target_link_libraries(probe_core PUBLIC glm::glm PRIVATE OpenEXR::OpenEXR Threads::Threads
                      ${CMAKE_DL_LIBS})

# libprobe_oiio.so: OpenImageIO behind a small interface (src/oiio_plugin.h), opened with dlopen
# the first time an image needs it (src/oiio_library.h), so that no executable links
# OpenImageIO and its ~260 shared libraries. Built beside the executables (bin/), where they
# look for it first; the build tree's path is their second place.
add_library(probe_oiio SHARED src/oiio_plugin.cpp)
target_link_libraries(probe_oiio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(probe_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_compile_definitions(probe_core PRIVATE
  PROBE_OIIO_BUILD_PATH="$<TARGET_FILE:probe_oiio>")
# Whatever links probe_core finds the library built.
add_dependencies(probe_core probe_oiio)
