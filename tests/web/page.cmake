# The web page (page_test.mjs): headless Chromium (Debian's /usr/bin/chromium, driven by
# playwright-core from node_modules here, installed from package-lock.json on first use)
# against the real probe-server. Missing node, npm, chromium or probe-server make the test
# FAIL with a message; it never skips for them. Screenshots: <build>/artifacts/page/.
find_program(PROBE_NODE node)
if(NOT PROBE_NODE)
  add_test(NAME web.page COMMAND sh -c "echo 'FAIL: node is missing; the page test needs Node.js (Debian: apt-get install nodejs npm)'; exit 1")
elseif(NOT TARGET probe-server)
  add_test(NAME web.page COMMAND sh -c "echo 'FAIL: probe-server is not part of this build'; exit 1")
else()
  set(_page_args $<TARGET_FILE:probe-server>)
  if(TARGET probe-sh)
    list(APPEND _page_args $<TARGET_FILE:probe-sh>)  # probe-sh --preview, the C++ preview
  endif()
  add_test(NAME web.page
    COMMAND ${PROBE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/page_test.mjs ${_page_args})
endif()
set_tests_properties(web.page PROPERTIES
  ENVIRONMENT "PAGE_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/page;PROBE_SHARED_DIR=${PROBE_SHARED_DIR}"
  RESOURCE_LOCK tests_web_node_modules TIMEOUT 480 LABELS web COST 65)
