# Tests that run in Node.js against the real npm packages pinned by package-lock.json
# (node_modules is installed on first use and ignored by git).

# The web page test (headless Chromium) and the web_npm_ci fixture that installs node_modules.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/page.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/page.cmake)
endif()

# The three.js export: probe-sh --format threejs read by the real `three` package
# (threejs_export_test.mjs). Its driver fails with a message when node or npm is missing and
# installs node_modules itself when run alone.
add_test(NAME web.threejs_export
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_threejs_export_test.sh $<TARGET_FILE:probe-sh> ${PROBE_SHARED_DIR})
set_tests_properties(web.threejs_export PROPERTIES
  RESOURCE_LOCK tests_web_node_modules TIMEOUT 300 LABELS web)
if(TEST web_npm_ci)
  set_tests_properties(web.threejs_export PROPERTIES FIXTURES_REQUIRED web_node_modules)
endif()
