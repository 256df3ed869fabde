#include "probe/frame.h"

namespace probe {

std::string_view frameName(Frame frame) { return frame == Frame::Paper ? "paper" : "threejs"; }

std::optional<Frame> parseFrame(std::string_view name) {
    if (name == "paper") return Frame::Paper;
    if (name == "threejs") return Frame::ThreeJs;
    return std::nullopt;
}

// paper = threejs with x negated (DESIGN.md, "Direction frames").
glm::dvec3 fromPaperFrame(glm::dvec3 d, Frame frame) {
    return frame == Frame::Paper ? d : glm::dvec3(-d.x, d.y, d.z);
}

}  // namespace probe
