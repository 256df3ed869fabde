// The probe id of the public contract (DESIGN.md): the lower-case hex SHA-256 of the image's
// bytes; for six faces, of their bytes concatenated in the order px nx py ny pz nz. Shared by
// probe-server (POST /v1/probes) and probe-sh, so that both name a probe alike.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace probe {

// `parts`: one image, or the six faces in the order px nx py ny pz nz.
std::string probeId(std::span<const std::string_view> parts);
// The id of one image file, read in blocks.
std::string probeIdOfFile(const std::string& path);

}  // namespace probe
