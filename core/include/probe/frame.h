// The two direction frames of the contract. `paper`: the frame of Ramamoorthi and Hanrahan's
// Table and prefilter.c. `threejs`: right-handed, +Y up, the frame in which three.js samples
// the same images. paper = threejs with x negated.
#pragma once

#include <optional>
#include <string_view>

#include <glm/vec3.hpp>

namespace probe {

enum class Frame { Paper, ThreeJs };

std::string_view frameName(Frame frame);  // "paper", "threejs"
std::optional<Frame> parseFrame(std::string_view name);

// A direction given in the paper frame, expressed in `frame` (and back: the map is an involution).
glm::dvec3 fromPaperFrame(glm::dvec3 paperDirection, Frame frame);

}  // namespace probe
