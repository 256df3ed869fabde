// Helpers of the renderer tests: a shared renderer, CPU oracles (sRGB, pixel -> normal),
// PNG decoding and probe images built from a radiance function over directions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "probe/coefficients.h"
#include "probe/image.h"
#include "probe/layout.h"
#include "probe/render/probe_preview.h"
#include "probe/render/renderer.h"

namespace probe::render::test {

// A synthetic probe: L00 dominant so E(n) > 0.2 everywhere (relative errors stay meaningful),
// every band present, and bright enough to reach the clamp at EV 1.5.
RadianceSH syntheticRadiance();

// One renderer for the whole test binary (2 threads, the default platform). Tests that need
// it assert it is available: a machine without EGL fails them, it does not skip them.
Renderer& sharedRenderer();
// Renders `request` now on the shared renderer; fails the current test unless the renderer is
// available and the render succeeds.
RenderResult renderOk(PreviewRequest request);

// The image position p in [-1, 1]^2 (x right, y up) of the centre of pixel (column, row),
// row 0 at the top, in a size x size preview.
glm::dvec2 pixelPosition(int column, int row, int size);
// The sphere normal the contract puts at p (dot(p, p) <= 1).
glm::dvec3 sphereNormal(glm::dvec2 p);
// The background direction of shaders/README.md: normalize(p.x, p.y, -1).
glm::dvec3 backgroundDirection(glm::dvec2 p);

// IEC 61966-2-1 transfer function of a value clamped to [0, 1].
double srgbEncode(double linear);

struct Rgba8 {
    int width = 0, height = 0;
    std::vector<std::uint8_t> pixels;  // 4 per pixel, top row first
    const std::uint8_t* at(int column, int row) const {
        return &pixels[(std::size_t(row) * std::size_t(width) + std::size_t(column)) * 4];
    }
};
// Decodes PNG bytes with OpenImageIO; fails the current test on error.
Rgba8 decodePng(const std::vector<std::uint8_t>& png);
// The whole file at `path`, as bytes or as text (empty when it cannot be read).
std::vector<std::uint8_t> readBytes(const std::filesystem::path& path);
std::string readText(const std::filesystem::path& path);

inline const float* floatPixel(const RenderResult& r, int column, int row) {
    return &r.rgba[(std::size_t(row) * std::size_t(r.width) + std::size_t(column)) * 4];
}

// An image of `layout` whose texels hold radiance(direction) (paper frame, texel centres).
Image probeImage(Layout layout, int width, int height,
                 const std::function<glm::dvec3(glm::dvec3)>& radiance);

// A small ambient term plus a narrow bright lobe around `spot` (paper frame, unit).
glm::dvec3 spotRadiance(glm::dvec3 spot, glm::dvec3 d);

// parsePreviewParams(bad) must refuse with BadParameter (bad_parameter) and name the key of
// bad[0]; returns its message ("" when it was accepted, which fails the test).
std::string previewParamRefusal(const QueryPairs& bad);

}  // namespace probe::render::test
