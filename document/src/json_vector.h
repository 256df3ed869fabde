// A vector as a JSON array, the way every document and export writes one.
#pragma once

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace probe::detail {

inline nlohmann::json vec3(glm::dvec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

}  // namespace probe::detail
