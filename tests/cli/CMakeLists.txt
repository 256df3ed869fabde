# probe-sh as a user runs it: the document's shape, exit codes 0/2/3 and one-line reasons.
add_test(NAME cli.probe_sh
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/probe_sh_test.py $<TARGET_FILE:probe-sh> ${PROBE_SHARED_DIR})
set_tests_properties(cli.probe_sh PROPERTIES LABELS "sanitize" TIMEOUT 300 COST 20)

# probe-sh starts without OpenImageIO: not in its NEEDED list or ldd's closure, never loaded
# for Radiance, OpenEXR and PFM, loaded on first use for a PNG, a clear refusal without it.
add_test(NAME cli.without_oiio
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/without_oiio_test.py $<TARGET_FILE:probe-sh>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.without_oiio PROPERTIES LABELS "sanitize" TIMEOUT 120)

# probe-sh loads libprobe_render.so (EGL, GLES) for --preview only; without it an analysis is
# the same and --preview exits 3 saying why.
add_test(NAME cli.preview_library
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/preview_library_test.py $<TARGET_FILE:probe-sh>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.preview_library PROPERTIES LABELS "sanitize" TIMEOUT 120)
