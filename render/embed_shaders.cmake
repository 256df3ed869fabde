# Writes OUTPUT, a C++ file holding the text of every file in SOURCES (a ;-list of paths) as
# probe::render::detail::kShaderFiles, {file name, text} pairs. Run with cmake -P at build time.
set(_body "")
set(_count 0)
foreach(_path IN LISTS SOURCES)
  get_filename_component(_name ${_path} NAME)
  file(READ ${_path} _text)
  string(FIND "${_text}" ")glsl\"" _clash)
  if(NOT _clash EQUAL -1)
    message(FATAL_ERROR "${_path} contains the raw-string delimiter )glsl\"")
  endif()
  string(APPEND _body "    {\"${_name}\", R\"glsl(${_text})glsl\"},\n")
  math(EXPR _count "${_count} + 1")
endforeach()
file(WRITE ${OUTPUT}.tmp
"// Generated from shaders/ by render/embed_shaders.cmake; do not edit.
#include <string_view>
#include <utility>

namespace probe::render::detail {

extern const std::pair<std::string_view, std::string_view> kShaderFiles[];
extern const int kShaderFileCount;

const std::pair<std::string_view, std::string_view> kShaderFiles[] = {
${_body}};
const int kShaderFileCount = ${_count};

}  // namespace probe::render::detail
")
file(COPY_FILE ${OUTPUT}.tmp ${OUTPUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUTPUT}.tmp)
