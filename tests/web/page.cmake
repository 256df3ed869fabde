# The web page (tests/web/page_test.mjs): headless Chromium (Debian's /usr/bin/chromium, driven
# by playwright-core from tests/web/node_modules) against the real probe-server. Missing node,
# chromium or probe-server make the test FAIL with a message; it never skips for them.
find_program(PROBE_NODE node)
find_program(PROBE_NPM npm)
set(_page_env
  "PAGE_TEST_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/page"
  "PROBE_SHARED_DIR=${PROBE_SHARED_DIR}")

# tests/web/node_modules from the committed package-lock.json (playwright-core, three), once
# per ctest run; other web tests can require the fixture web_node_modules too.
if(NOT TEST web_npm_ci)
  if(PROBE_NPM)
    add_test(NAME web_npm_ci
      COMMAND ${PROBE_NPM} ci --no-audit --no-fund --loglevel=error
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  else()
    add_test(NAME web_npm_ci COMMAND sh -c "echo 'npm is missing: run script/bootstrap (Debian nodejs npm)'; exit 1")
  endif()
  set_tests_properties(web_npm_ci PROPERTIES FIXTURES_SETUP web_node_modules TIMEOUT 300 LABELS web)
endif()

if(NOT PROBE_NODE)
  add_test(NAME web_page COMMAND sh -c "echo 'node is missing: run script/bootstrap (Debian nodejs)'; exit 1")
elseif(NOT TARGET probe-server)
  add_test(NAME web_page COMMAND sh -c "echo 'probe-server is not part of this build'; exit 1")
else()
  add_test(NAME web_page
    COMMAND ${PROBE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/page_test.mjs $<TARGET_FILE:probe-server>)
endif()
set_tests_properties(web_page PROPERTIES
  ENVIRONMENT "${_page_env}" FIXTURES_REQUIRED web_node_modules TIMEOUT 300 LABELS web)
