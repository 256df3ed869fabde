// Shared by the export tests: the 26 normals, probes with every coefficient non-zero, and
// tolerances relative to the largest value compared.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "probe/probe.h"

namespace probe::testing {

// The 26 directions of the 3x3x3 grid around the origin: 6 faces, 12 edges, 8 corners.
inline std::vector<glm::dvec3> normals26() {
    std::vector<glm::dvec3> n;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z)
                if (x || y || z) n.push_back(glm::normalize(glm::dvec3(x, y, z)));
    return n;
}

// A 64 x 32 equirect (the three.js convention of layout.h) whose channels vary differently
// with direction, plus an optional bright texel: every l <= 2 coefficient is non-zero.
inline Image colourfulEquirect(int spotX = -1, int spotY = -1, float spot = 0.0f) {
    Image image(64, 32);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const double u = (x + 0.5) / image.width, v = (y + 0.5) / image.height;
            float* t = image.texel(x, y);
            t[0] = float(1.0 + 0.8 * u + 0.3 * v * v);
            t[1] = float(0.5 + 0.4 * std::sin(6.0 * u) * v + 0.2 * u * v);
            t[2] = float(0.2 + 0.9 * (1.0 - v) * (1.0 - v) + 0.1 * std::cos(3.0 * u));
        }
    if (spotX >= 0) {
        float* t = image.texel(spotX, spotY);
        t[0] = t[1] = t[2] = spot;
    }
    return image;
}

inline ProbeResult analyze(const Image& image, Frame frame, int order = 2) {
    ProbeOptions options;
    options.layout = Layout::Equirect;
    options.frame = frame;
    options.order = order;
    return analyzeImage(image, options);
}

// max |a_i - b_i| / max |b_i| over all the values compared, per channel.
struct RelativeError {
    glm::dvec3 maxDiff{0.0}, maxRef{0.0};
    void add(glm::dvec3 got, glm::dvec3 want) {
        maxDiff = glm::max(maxDiff, glm::abs(got - want));
        maxRef = glm::max(maxRef, glm::abs(want));
    }
    double worst() const {
        double w = 0.0;
        for (int c = 0; c < 3; ++c) w = std::max(w, maxDiff[c] / std::max(maxRef[c], 1e-300));
        return w;
    }
};

}  // namespace probe::testing
