// Internal to core: libprobe_oiio.so (oiio_plugin.h), opened with dlopen the first time an
// image needs OpenImageIO, once per process. Looked for, in order: the path in the environment
// variable PROBE_OIIO_LIBRARY (only there, when set), beside the executable, in the build tree
// it was built in, then by the dynamic loader's own search (LD_LIBRARY_PATH, ld.so.cache).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "oiio_plugin.h"

namespace probe::detail {

// The bytes (which must outlive the result) opened with OpenImageIO's plugin `format`, as if
// named `name`. `what` names the files for the error when the library cannot be loaded
// ("PNG/TIFF/JPEG"). Throws Error: Undecodable "unsupported_media" ("this build cannot read
// <what>: <why>") when the library is missing; nullptr with OpenImageIO's words in `error`
// when OpenImageIO cannot open the bytes.
std::unique_ptr<OiioImage> openOiioMemory(std::span<const std::uint8_t> bytes, const char* format,
                                          const std::string& name, const std::string& what,
                                          std::string& error);

// A file by name, its format told by OpenImageIO. Throws as openOiioMemory.
std::unique_ptr<OiioImage> openOiioFile(const std::string& path, const std::string& what,
                                        std::string& error);

}  // namespace probe::detail
