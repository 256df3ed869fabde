# bench/peers's two checks (the benchmark itself is never part of the test run):
#  - peers.mapping: each peer's frame and basis mapping on the band-limited probe
#    (bench/peers/mapping_test.mjs; three.js in headless Chromium, Babylon.js in Node.js);
#  - peers.smoke: bench/peers/peers.mjs --smoke (256x128 probes, one run) starts, measures
#    every tool and writes its table and plot (bench/peers/smoke_test.sh).
# Their driver installs the pinned npm packages (bench/peers/package-lock.json) when
# node_modules lacks them; a missing node, npm or chromium FAILS the test, as in tests/web.
set(_peers ${CMAKE_SOURCE_DIR}/bench/peers)
add_test(NAME peers.mapping
  COMMAND ${_peers}/run_test.sh mapping $<TARGET_FILE:peers-bench> $<TARGET_FILE:probe-sh>)
add_test(NAME peers.smoke
  COMMAND ${_peers}/run_test.sh smoke $<TARGET_FILE:peers-bench> $<TARGET_FILE:probe-sh>)
set_tests_properties(peers.mapping peers.smoke PROPERTIES
  RESOURCE_LOCK bench_peers_node_modules TIMEOUT 300 LABELS peers)
# Measured seconds, so that CTest starts them early.
set_tests_properties(peers.smoke PROPERTIES COST 25)
set_tests_properties(peers.mapping PROPERTIES COST 13)
