#include "probe/resample.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "probe/error.h"

namespace probe {
namespace {

constexpr int kMinSplats = 4;  // fewer source texels than this: supersample the result texel
constexpr int kSupersample = 4;

struct Accumulator {
    glm::dvec3 radianceTimesSolidAngle{0.0};
    double solidAngle = 0.0;
    int count = 0;
};

// The result texel whose equirect cell (in `frame`) contains the paper direction `paper`.
std::size_t resultTexel(glm::dvec3 paper, Frame frame, int width, int height) {
    // Directions of the result are read in `frame`; directionToPixel's equirect reads them as
    // three.js directions given in the paper frame, hence the second conversion.
    const glm::dvec3 inFrame = fromPaperFrame(paper, frame);
    const glm::dvec2 p = directionToPixel(Layout::Equirect, width, height, fromPaperFrame(inFrame, Frame::ThreeJs));
    const int x = std::clamp(int(std::floor(p.x)), 0, width - 1);
    const int y = std::clamp(int(std::floor(p.y)), 0, height - 1);
    return std::size_t(y) * std::size_t(width) + std::size_t(x);
}

// The paper direction that sub-position (i, j) of result texel (x, y) shows.
glm::dvec3 resultDirection(Frame frame, int width, int height, int x, int y, int i, int j) {
    const TexelGeometry fine = texelGeometry(Layout::Equirect, width * kSupersample, height * kSupersample,
                                             x * kSupersample + i, y * kSupersample + j);
    const glm::dvec3 inFrame = fromPaperFrame(fine.direction, Frame::ThreeJs);
    return fromPaperFrame(inFrame, frame);  // the map is an involution: frame -> paper
}

std::vector<Accumulator> splat(const Image& image, Layout layout, Frame frame, int width, int height) {
    std::vector<Accumulator> cells(std::size_t(width) * std::size_t(height));
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const TexelGeometry g = texelGeometry(layout, image.width, image.height, x, y);
            if (g.solidAngle <= 0.0) continue;
            const float* L = image.texel(x, y);
            Accumulator& cell = cells[resultTexel(g.direction, frame, width, height)];
            cell.radianceTimesSolidAngle += glm::dvec3(L[0], L[1], L[2]) * g.solidAngle;
            cell.solidAngle += g.solidAngle;
            ++cell.count;
        }
    }
    return cells;
}

glm::dvec3 nearest(const Image& image, Layout layout, glm::dvec3 paper) {
    const glm::dvec2 p = directionToPixel(layout, image.width, image.height, paper);
    const int x = std::clamp(int(std::floor(p.x)), 0, image.width - 1);
    const int y = std::clamp(int(std::floor(p.y)), 0, image.height - 1);
    const float* L = image.texel(x, y);
    return {L[0], L[1], L[2]};
}

glm::dvec3 supersample(const Image& image, Layout layout, Frame frame, int width, int height, int x, int y) {
    glm::dvec3 sum(0.0);
    for (int j = 0; j < kSupersample; ++j) {
        for (int i = 0; i < kSupersample; ++i) {
            sum += nearest(image, layout, resultDirection(frame, width, height, x, y, i, j));
        }
    }
    return sum / double(kSupersample * kSupersample);
}

}  // namespace

Image resampleToEquirect(const Image& image, Layout layout, Frame frame, int width, int height) {
    if (height < 1 || width != 2 * height || height > 8192) {
        throw Error(ErrorKind::BadParameter, "bad_size",
                    "equirect size must be 2h x h with 1 <= h <= 8192, got " + std::to_string(width) +
                        "x" + std::to_string(height));
    }
    const std::vector<Accumulator> cells = splat(image, layout, frame, width, height);
    Image out(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const Accumulator& cell = cells[std::size_t(y) * std::size_t(width) + std::size_t(x)];
            const glm::dvec3 L = cell.count >= kMinSplats
                                     ? cell.radianceTimesSolidAngle / cell.solidAngle
                                     : supersample(image, layout, frame, width, height, x, y);
            float* texel = out.texel(x, y);
            texel[0] = float(L.x);
            texel[1] = float(L.y);
            texel[2] = float(L.z);
        }
    }
    return out;
}

}  // namespace probe
