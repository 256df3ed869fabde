# probe_document: request parameters, the JSON probe document, the probe id. Shared by
# probe-sh and probe-server.
add_library(probe_document
  src/params.cpp
  src/document.cpp
  src/parse_probe_document.cpp
  src/exports_format.cpp
  src/probe_id.cpp
  src/sha256.cpp
)
target_include_directories(probe_document PUBLIC include)
target_link_libraries(probe_document PUBLIC probe_core nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
