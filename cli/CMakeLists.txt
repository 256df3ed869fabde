# probe-sh: the offline tool. It parses options and prints; the libraries do the work.
add_executable(probe-sh probe_sh.cpp inputs.cpp analysis.cpp batch.cpp)
target_link_libraries(probe-sh PRIVATE probe_document probe_render probe_core)
