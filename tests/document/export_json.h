// Shared by the document export tests: the probe id they export under, and JSON rows read back
// as vectors.
#pragma once

#include <string>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

namespace probe::testing {

// Any 64-hex-digit id: the exports only copy it.
inline const std::string kExportId = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";

inline glm::dvec3 row3(const nlohmann::json& j) {
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

inline glm::dvec4 row4(const nlohmann::json& j) {
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), j[3].get<double>()};
}

}  // namespace probe::testing
