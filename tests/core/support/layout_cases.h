// An image shape in one layout, and the families of shapes the layout and projection tests
// sweep: every layout at chosen equirect heights, disc sizes and cube face sizes.
#pragma once

#include <initializer_list>
#include <string>
#include <vector>

#include "probe/layout.h"

namespace probe_test {

struct LayoutCase {
    probe::Layout layout;
    int width, height;
};

inline std::string describe(const LayoutCase& c) {
    return std::string(probe::layoutName(c.layout)) + " " + std::to_string(c.width) + "x" +
           std::to_string(c.height);
}

// Equirect 2h x h, angular and mirror ball n x n, and for each face size f the crosses
// (4f x 3f, 3f x 4f), the strips (6f x f, f x 6f) and six faces (6f x f).
inline std::vector<LayoutCase> layoutCases(std::initializer_list<int> equirectHeights,
                                           std::initializer_list<int> discSizes,
                                           std::initializer_list<int> faceSizes) {
    using probe::Layout;
    std::vector<LayoutCase> cases;
    for (int h : equirectHeights) cases.push_back({Layout::Equirect, 2 * h, h});
    for (int n : discSizes) {
        cases.push_back({Layout::Angular, n, n});
        cases.push_back({Layout::MirrorBall, n, n});
    }
    for (int f : faceSizes) {
        cases.push_back({Layout::Cross, 4 * f, 3 * f});
        cases.push_back({Layout::Cross, 3 * f, 4 * f});
        cases.push_back({Layout::Strip, 6 * f, f});
        cases.push_back({Layout::Strip, f, 6 * f});
        cases.push_back({Layout::Faces, 6 * f, f});
    }
    return cases;
}

}  // namespace probe_test
