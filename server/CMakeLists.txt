# probe-server: the HTTP service, one static library per layer of src/ (each includes from
# src/, e.g. "storage/cache.h"), so that the unit tests (tests/server) can use the cache,
# options, service and transport without sockets:
#   storage/    memory LRU, disk store, Redis store, result bundles
#   service/    the probe service, its compute gate and in-flight table, previews, metrics
#   transport/  listener, event loop, connections, request receiving and its limits
#   http/       the route table and its routes, errors, static files, OpenAPI, access log
#   options.*   the command line;  server.*  all of it assembled (runServer, InProcessServer)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# hiredis 0.14 (Debian libhiredis-dev) for the Redis cache backend; its CMake config sets only
# variables, pkg-config gives a target (include dir /usr/include/hiredis).
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

add_library(probe_server_storage STATIC
  src/storage/memory_lru.cpp
  src/storage/disk_store.cpp
  src/storage/cache.cpp
  src/storage/redis_store.cpp
  src/storage/result_bundle.cpp
)
target_include_directories(probe_server_storage PUBLIC src)
target_link_libraries(probe_server_storage
  PUBLIC probe_document probe_core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::HIREDIS)

add_library(probe_server_service STATIC
  src/service/metrics.cpp
  src/service/service.cpp
)
target_link_libraries(probe_server_service PUBLIC probe_server_storage)

add_library(probe_server_transport STATIC
  src/transport/request_limits.cpp
  src/transport/receive_buffer.cpp
  src/transport/message_syntax.cpp
  src/transport/request_receiver.cpp
  src/transport/connection_caps.cpp
  src/transport/connection.cpp
  src/transport/event_loop.cpp
  src/transport/listener.cpp
)
target_include_directories(probe_server_transport PUBLIC src)
target_link_libraries(probe_server_transport PUBLIC probe_document Threads::Threads)

add_library(probe_server_options STATIC src/options.cpp)
target_link_libraries(probe_server_options PUBLIC probe_server_storage)

# httplib's headers are part of http/'s (its flags must reach every file that includes them).
add_library(probe_server_http STATIC
  src/http/errors.cpp
  src/http/access_log.cpp
  src/http/bearer_auth.cpp
  src/http/api_parameters.cpp
  src/http/route_table.cpp
  src/http/openapi.cpp
  src/http/httplib_bridge.cpp
  src/http/replies.cpp
  src/http/static_files.cpp
  src/http/app.cpp
  src/http/probe_routes.cpp
  src/http/health_routes.cpp
)
target_link_libraries(probe_server_http
  PUBLIC probe_server_service probe_server_transport probe_server_options PkgConfig::HTTPLIB)
# Where `GET /` finds web/ and shaders/ by default (also searched beside the binary).
set_source_files_properties(src/http/app.cpp PROPERTIES
  COMPILE_DEFINITIONS "PROBE_SOURCE_DIR=\"${CMAKE_SOURCE_DIR}\"")

add_library(probe_server_lib STATIC src/server.cpp)
target_link_libraries(probe_server_lib PUBLIC probe_server_http)

# The EGL preview renderer behind the PreviewRenderer hook (render/), and the binary; not in
# the fuzz build, which has no render/ and fuzzes the library (tests/fuzz/fuzz_http.cpp).
if(TARGET probe_render)
  add_library(probe_server_preview STATIC src/service/egl_preview_renderer.cpp)
  target_link_libraries(probe_server_preview PUBLIC probe_server_service PRIVATE probe_render)

  add_executable(probe-server main.cpp)
  target_link_libraries(probe-server PRIVATE probe_server_preview probe_server_lib)
endif()
