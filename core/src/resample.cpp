#include "probe/resample.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "probe/error.h"

namespace probe {
namespace {

constexpr int kMinSupersample = 2;
constexpr int kMaxSupersample = 6;

// S x S samples per result texel: about one per source texel, within [2, 6] per axis.
int supersampling(const Image& image, int width, int height) {
    const double ratio = double(image.texelCount()) / (double(width) * double(height));
    return std::clamp(int(std::ceil(std::sqrt(ratio))), kMinSupersample, kMaxSupersample);
}

// The paper direction that sub-position (i, j) of result texel (x, y) shows: the equirect
// direction of layout.h at the finer grid's texel, read in `frame`.
glm::dvec3 sampleDirection(Frame frame, int width, int height, int S, int x, int y, int i, int j) {
    const TexelGeometry fine = texelGeometry(Layout::Equirect, width * S, height * S, x * S + i, y * S + j);
    // texelGeometry gives the paper direction of a three.js equirect; as three.js coordinates
    // read in `frame`, that is fromPaperFrame(fine, ThreeJs); back to paper: fromPaperFrame(., frame).
    return fromPaperFrame(fromPaperFrame(fine.direction, Frame::ThreeJs), frame);
}

bool discLayout(Layout layout) { return layout == Layout::Angular || layout == Layout::MirrorBall; }

// Disc layouts: the texel whose centre is inside the unit disc nearest to pixel position p
// (a direction at the rim can round onto a corner texel that sees nothing).
glm::ivec2 insideDisc(glm::ivec2 texel, glm::dvec2 p, int width) {
    const double radius = 0.5 * width;
    const glm::dvec2 centre(radius, radius);
    const glm::dvec2 texelCentre = glm::dvec2(texel) + 0.5;
    if (glm::length(texelCentre - centre) <= radius) return texel;
    const glm::dvec2 inward = p - centre;
    const double length = glm::length(inward);
    if (length <= 0.0) return texel;
    const glm::dvec2 q = centre + inward * std::max(0.0, (length - 1.0) / length);
    return glm::ivec2(glm::floor(q));
}

glm::dvec3 nearest(const Image& image, Layout layout, glm::dvec3 paper) {
    const glm::dvec2 p = directionToPixel(layout, image.width, image.height, paper);
    glm::ivec2 texel(int(std::floor(p.x)), int(std::floor(p.y)));
    if (discLayout(layout)) texel = insideDisc(texel, p, image.width);
    const int x = std::clamp(texel.x, 0, image.width - 1);
    const int y = std::clamp(texel.y, 0, image.height - 1);
    const float* L = image.texel(x, y);
    return {L[0], L[1], L[2]};
}

}  // namespace

Image resampleToEquirect(const Image& image, Layout layout, Frame frame, int width, int height) {
    if (height < 1 || width != 2 * height || height > 8192) {
        throw Error(ErrorKind::BadParameter, "bad_size",
                    "equirect size must be 2h x h with 1 <= h <= 8192, got " + std::to_string(width) +
                        "x" + std::to_string(height));
    }
    const int S = supersampling(image, width, height);
    Image out(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            glm::dvec3 sum(0.0);
            for (int j = 0; j < S; ++j) {
                for (int i = 0; i < S; ++i) {
                    sum += nearest(image, layout, sampleDirection(frame, width, height, S, x, y, i, j));
                }
            }
            const glm::dvec3 L = sum / double(S * S);
            float* texel = out.texel(x, y);
            texel[0] = float(L.x);
            texel[1] = float(L.y);
            texel[2] = float(L.z);
        }
    }
    return out;
}

}  // namespace probe
