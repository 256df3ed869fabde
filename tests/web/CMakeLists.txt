# Tests that run in Node.js against the real npm packages pinned by package-lock.json
# (node_modules is installed on first use and ignored by git).

# The web page test (headless Chromium) and the web_npm_ci fixture that installs node_modules.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/page.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/page.cmake)
endif()

# The exports inside their real consumers: probe-sh --format threejs read by the `three`
# package (threejs_export_test.mjs), probe-sh --format gltf loaded by Babylon.js's glTF loader
# (babylon_gltf_export_test.mjs), the Khronos glTF Validator reading the same file
# (gltf_validator_export_test.mjs), and probe-sh --format filament lighting a sphere in the real
# Filament engine in headless Chromium (filament_export_test.mjs; its docs snippet fetches from
# the probe-server beside probe-sh). The driver fails with a message when node or npm is missing
# and installs node_modules itself when run alone.
foreach(_export threejs babylon_gltf gltf_validator filament)
  add_test(NAME web.${_export}_export
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_export_test.sh ${_export}_export_test.mjs
            $<TARGET_FILE:probe-sh> ${PROBE_SHARED_DIR})
  set_tests_properties(web.${_export}_export PROPERTIES
    RESOURCE_LOCK tests_web_node_modules TIMEOUT 300 LABELS web)
  if(TEST web_npm_ci)
    set_tests_properties(web.${_export}_export PROPERTIES FIXTURES_REQUIRED web_node_modules)
  endif()
endforeach()

# web/README.md's three.js embedding blocks, run as written in the pinned `three` in headless
# Chromium against the real probe-server (threejs_embedding_test.mjs). Fails, never skips, when
# node, npm, chromium or probe-server is missing.
if(PROBE_NODE AND TARGET probe-server)
  add_test(NAME web.threejs_embedding
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_export_test.sh threejs_embedding_test.mjs $<TARGET_FILE:probe-server>)
else()
  add_test(NAME web.threejs_embedding COMMAND sh -c "echo 'FAIL: the three.js embedding test needs node and probe-server'; exit 1")
endif()
set_tests_properties(web.threejs_embedding PROPERTIES
  RESOURCE_LOCK tests_web_node_modules TIMEOUT 300 LABELS web)
if(TEST web_npm_ci)
  set_tests_properties(web.threejs_embedding PROPERTIES FIXTURES_REQUIRED web_node_modules)
endif()
