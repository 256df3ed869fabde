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
  src/exports.cpp
  src/projector.cpp
  src/projection_kernels.cpp
  src/chunk_sums.cpp
  src/radiance.cpp
  src/radiance_decode.cpp
  src/radiance_analysis.cpp
  src/row_blocks.cpp
  src/block_analysis.cpp
  src/openexr.cpp
  src/openexr_blocks.cpp
  src/projection_tables.cpp
  src/error_model.cpp
  src/window.cpp
  src/stream.cpp
  src/probe.cpp
  src/exposure.cpp
  src/quadrature.cpp
)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/resample.cpp)
  target_sources(probe_core PRIVATE src/resample.cpp)
endif()
target_include_directories(probe_core PUBLIC include)
target_link_libraries(probe_core PUBLIC glm::glm PRIVATE OpenImageIO::OpenImageIO OpenEXR::OpenEXR
                      Threads::Threads)
