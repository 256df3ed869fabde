#include "render_test_support.h"

#include "probe/error.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace probe::render::test {

RadianceSH syntheticRadiance() {
    RadianceSH L(2);
    L.L = {{1.00, 0.90, 0.80}, {0.20, -0.15, 0.10}, {0.15, 0.20, -0.15}, {-0.20, 0.10, 0.20},
           {0.06, -0.05, 0.04}, {-0.05, 0.06, 0.05}, {0.08, 0.02, -0.06}, {0.05, -0.07, 0.05},
           {-0.06, 0.04, 0.07}};
    return L;
}

Renderer& sharedRenderer() {
    static std::unique_ptr<Renderer> renderer = Renderer::create(2);
    return *renderer;
}

RenderResult renderOk(PreviewRequest request) {
    Renderer& renderer = sharedRenderer();
    EXPECT_TRUE(renderer.available()) << renderer.unavailableReason();
    RenderResult result = renderer.renderNow(std::move(request));
    EXPECT_TRUE(result.ok()) << renderStatusName(result.status) << ": " << result.error;
    return result;
}

glm::dvec2 pixelPosition(int column, int row, int size) {
    return {2.0 * (column + 0.5) / size - 1.0, 1.0 - 2.0 * (row + 0.5) / size};
}

glm::dvec3 sphereNormal(glm::dvec2 p) {
    return {p.x, p.y, std::sqrt(std::max(0.0, 1.0 - glm::dot(p, p)))};
}

glm::dvec3 backgroundDirection(glm::dvec2 p) { return glm::normalize(glm::dvec3(p, -1.0)); }

double srgbEncode(double linear) {
    const double c = std::clamp(linear, 0.0, 1.0);
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

std::vector<std::uint8_t> readBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

Rgba8 decodePng(const std::vector<std::uint8_t>& png) {
    Rgba8 out;
    OIIO::Filesystem::IOMemReader memory(png.data(), png.size());
    auto in = OIIO::ImageInput::open("preview.png", nullptr, &memory);
    if (!in) {
        ADD_FAILURE() << "PNG decode: " << OIIO::geterror();
        return out;
    }
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.nchannels, 4);
    EXPECT_EQ(spec.format, OIIO::TypeDesc::UINT8);
    out.width = spec.width;
    out.height = spec.height;
    out.pixels.resize(std::size_t(spec.width) * std::size_t(spec.height) * 4);
    if (!in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, out.pixels.data())) {
        ADD_FAILURE() << "PNG read: " << in->geterror();
    }
    return out;
}

Image probeImage(Layout layout, int width, int height,
                 const std::function<glm::dvec3(glm::dvec3)>& radiance) {
    Image image(width, height);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const TexelGeometry g = texelGeometry(layout, width, height, x, y);
            const glm::dvec3 L = g.solidAngle > 0.0 ? radiance(g.direction) : glm::dvec3(0.0);
            float* texel = image.texel(x, y);
            texel[0] = float(L.x);
            texel[1] = float(L.y);
            texel[2] = float(L.z);
        }
    }
    return image;
}

glm::dvec3 spotRadiance(glm::dvec3 spot, glm::dvec3 d) {
    const double lobe = std::exp((glm::dot(spot, d) - 1.0) / 0.01);  // about 8 degrees wide
    return glm::dvec3(0.05) + glm::dvec3(40.0, 30.0, 20.0) * lobe;
}

std::string previewParamRefusal(const QueryPairs& bad) {
    try {
        parsePreviewParams(bad);
        ADD_FAILURE() << bad[0].first << "=" << bad[0].second << " was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadParameter);
        EXPECT_EQ(e.code(), "bad_parameter");
        EXPECT_NE(std::string(e.what()).find(bad[0].first), std::string::npos) << e.what();
        return e.what();
    }
    return "";
}

}  // namespace probe::render::test
