# The READMEs' commands as a reader runs them: every ```sh block of README.md, web/README.md and
# server/README.md against the real probe-sh and a real probe-server on a free loopback port
# (tests/docs/README.md: which blocks run and how their output is checked).
add_test(NAME docs.readme_commands
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.py ${CMAKE_SOURCE_DIR}
                 $<TARGET_FILE_DIR:probe-server>)
set_tests_properties(docs.readme_commands PROPERTIES TIMEOUT 600 COST 20)
