# probe-server: the HTTP service. probe_server_lib holds everything but main() so that the
# unit tests (tests/server) can use the cache, options and service without sockets.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# hiredis 0.14 (Debian libhiredis-dev) for the Redis cache backend; its CMake config sets only
# variables, pkg-config gives a target (include dir /usr/include/hiredis).
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

add_library(probe_server_lib STATIC
  src/options.cpp
  src/storage/memory_lru.cpp
  src/storage/disk_store.cpp
  src/storage/cache.cpp
  src/storage/redis_store.cpp
  src/service/metrics.cpp
  src/http/static_files.cpp
  src/storage/result_bundle.cpp
  src/service/service.cpp
  src/transport/request_limits.cpp
  src/transport/connection.cpp
  src/transport/idle_connections.cpp
  src/transport/listener.cpp
  src/http_server.cpp
)
target_include_directories(probe_server_lib PUBLIC src)
target_link_libraries(probe_server_lib
  PUBLIC probe_document probe_core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HTTPLIB PkgConfig::HIREDIS)
# Where `GET /` finds web/ and shaders/ by default (also searched beside the binary).
set_source_files_properties(src/http_server.cpp PROPERTIES
  COMPILE_DEFINITIONS "PROBE_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")

# The EGL preview renderer behind the PreviewRenderer hook (render/), and the binary; not in
# the fuzz build, which has no render/ and fuzzes the library (tests/fuzz/fuzz_http.cpp).
if(TARGET probe_render)
  add_library(probe_server_preview STATIC src/service/egl_preview_renderer.cpp)
  target_link_libraries(probe_server_preview PUBLIC probe_server_lib PRIVATE probe_render)

  add_executable(probe-server main.cpp)
  target_link_libraries(probe-server PRIVATE probe_server_preview probe_server_lib)
endif()
