// Whether a light parameter is finite and inside its accepted range, per component for a
// vector: the one rule the preview's query parser and its request validation share.
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

namespace probe::render::detail {

inline bool within(double v, double low, double high) { return std::isfinite(v) && v >= low && v <= high; }

inline bool within(const glm::dvec3& v, double low, double high) {
    return within(v.x, low, high) && within(v.y, low, high) && within(v.z, low, high);
}

}  // namespace probe::render::detail
