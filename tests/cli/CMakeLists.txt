# probe-sh as a user runs it: the document's shape, exit codes 0/2/3 and one-line reasons.
add_test(NAME cli.probe_sh
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/probe_sh_test.py $<TARGET_FILE:probe-sh> ${PROBE_SHARED_DIR})
set_tests_properties(cli.probe_sh PROPERTIES LABELS "sanitize" TIMEOUT 300 COST 20)
