# probe-server tests.
#   server.unit: the cache tiers, coalescing, admission, options, bundles, static files and
#                metrics, in-process and without sockets.
#   server.http: the REAL probe-server binary started on free loopback ports, driven over HTTP.
pkg_check_modules(HTTPLIB_TEST REQUIRED IMPORTED_TARGET cpp-httplib)

# The real probe-server as a child process on a free loopback port (server_process.h), compiled
# once for the four programs that start one.
add_library(server_test_process STATIC server_process.cpp)
target_include_directories(server_test_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(server_test_process PUBLIC
  OpenImageIO::OpenImageIO PkgConfig::HTTPLIB_TEST nlohmann_json::nlohmann_json GTest::gtest Threads::Threads)
target_compile_definitions(server_test_process PRIVATE PROBE_SERVER_BIN="$<TARGET_FILE:probe-server>")
add_dependencies(server_test_process probe-server)

add_executable(server_unit_tests
  access_log_test.cpp
  cache_test.cpp
  concurrency_test.cpp
  connection_caps_test.cpp
  options_test.cpp
  parts_test.cpp
  redis_store_test.cpp
  request_limiter_test.cpp
  request_receiver_test.cpp
  service_test.cpp
)
target_link_libraries(server_unit_tests PRIVATE probe_server_lib GTest::gtest_main)
probe_add_gtest(server.unit server_unit_tests TIMEOUT 300)

# server.replicas: a real redis-server, two probe-server replicas with --cache redis://... and
# nginx in front of them (script/bootstrap installs both; skipped, and reported so, without).
pkg_check_modules(HIREDIS_TEST REQUIRED IMPORTED_TARGET hiredis)
add_executable(server_replicas_tests replicas_test.cpp)
target_link_libraries(server_replicas_tests PRIVATE
  server_test_process
  probe_server_lib PkgConfig::HTTPLIB_TEST PkgConfig::HIREDIS_TEST
  GTest::gtest_main Threads::Threads)
target_compile_definitions(server_replicas_tests PRIVATE
  PROBE_SERVER_BIN="$<TARGET_FILE:probe-server>")
add_dependencies(server_replicas_tests probe-server)
probe_add_gtest(server.replicas server_replicas_tests TIMEOUT 120)

add_executable(server_http_tests http_test.cpp)
target_link_libraries(server_http_tests PRIVATE
  server_test_process
  probe_document PkgConfig::HTTPLIB_TEST GTest::gtest_main Threads::Threads)
target_compile_definitions(server_http_tests PRIVATE
  PROBE_SERVER_BIN="$<TARGET_FILE:probe-server>"
  PROBE_SHARED_DIR="${PROBE_SHARED_DIR}"
  PROBE_WEB_PROBES_DIR="${CMAKE_SOURCE_DIR}/web/probes")
add_dependencies(server_http_tests probe-server)
# The cases share little state, but each starts its own server.
probe_add_gtest(server.http server_http_tests TIMEOUT 300 COST 13)

# Faults: kill -9 mid-write, an unwritable cache folder, slow and vanishing clients, tokens,
# CORS allow-lists; and what a 201 promises when each write of an upload fails (an injected
# failure at each, a real full tmpfs); real processes like server.http.
add_executable(server_fault_tests faults_test.cpp storage_truth_test.cpp)
target_link_libraries(server_fault_tests PRIVATE
  server_test_process
  probe_server_lib probe_document PkgConfig::HTTPLIB_TEST
  GTest::gtest_main Threads::Threads)
target_compile_definitions(server_fault_tests PRIVATE
  PROBE_SERVER_BIN="$<TARGET_FILE:probe-server>")
add_dependencies(server_fault_tests probe-server)
probe_add_gtest(server.faults server_fault_tests TIMEOUT 240 COST 22)

# Slow and greedy clients: a thousand tricklers, the connection caps, the body budget and a
# slow reader of a 2048-px preview; real processes like server.http (short timeouts by
# options keep it to seconds).
add_executable(server_slow_client_tests slow_clients_test.cpp)
target_link_libraries(server_slow_client_tests PRIVATE
  server_test_process
  probe_document PkgConfig::HTTPLIB_TEST GTest::gtest_main Threads::Threads)
target_compile_definitions(server_slow_client_tests PRIVATE
  PROBE_SERVER_BIN="$<TARGET_FILE:probe-server>")
add_dependencies(server_slow_client_tests probe-server)
probe_add_gtest(server.slow_clients server_slow_client_tests TIMEOUT 120)
set_tests_properties(server.slow_clients PROPERTIES RUN_SERIAL TRUE)

# GET /openapi.json, and real answers of a real server validated against it by ajv (npm,
# pinned in tests/web/package-lock.json).
add_test(NAME server.openapi
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_openapi_test.sh $<TARGET_FILE:probe-server>)
set_tests_properties(server.openapi PROPERTIES
  RESOURCE_LOCK tests_web_node_modules TIMEOUT 180 LABELS web)

# server/README.md's table of statuses and codes, each row provoked once against real servers.
add_test(NAME server.error_table COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/error_table_test.py
  $<TARGET_FILE:probe-server> ${CMAKE_SOURCE_DIR}/server/README.md)
set_tests_properties(server.error_table PROPERTIES TIMEOUT 120)

# probe-server starts without OpenImageIO and loads it for the first PNG; without it, it still
# serves .hdr, .exr and .pfm and refuses a PNG saying why.
add_test(NAME server.without_oiio COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/without_oiio_test.py
  $<TARGET_FILE:probe-server> ${CMAKE_SOURCE_DIR})
set_tests_properties(server.without_oiio PROPERTIES TIMEOUT 120)

# The preview renderer starts in the background once probe-server listens ("starting", then
# "ok"); --renderer none and a missing libprobe_render.so never load the GL stack.
add_test(NAME server.renderer_start COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/renderer_start_test.py
  $<TARGET_FILE:probe-server>)
set_tests_properties(server.renderer_start PROPERTIES TIMEOUT 120)

# docker/ without a container engine: compose files parse and name real options, nginx -t on
# nginx.conf, the runtime image's packages hold every library probe-server needs.
add_test(NAME server.docker COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docker_test.py
  --bin $<TARGET_FILE:probe-server> --root ${CMAKE_SOURCE_DIR})

# The transport against the real probe-server over raw sockets: RFC 9112 framing (a table,
# also through the in-process path fuzz-http drives), the SIGTERM drain, the per-address cap
# under reconnects, bearer tokens and what the access log leaves out.
add_executable(server_transport_tests
  auth_log_test.cpp
  drain_test.cpp
  framing_test.cpp
  raw_http.cpp
  reconnect_cap_test.cpp
)
target_link_libraries(server_transport_tests PRIVATE
  server_test_process probe_server_lib GTest::gtest_main Threads::Threads)
add_dependencies(server_transport_tests probe-server)
probe_add_gtest(server.transport server_transport_tests TIMEOUT 180)
