// The preview's lights (preview.h, PreviewLighting; shaders/common.glsl, blinnPhong): off by
// default and then bit for bit the preview without lights (that shader is kept in oracle/ and
// drawn beside the current one); on, every sphere pixel against a CPU Blinn-Phong.
#include <cmath>
#include <numbers>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "egl_display.h"  // render/src: white-box access to the context and the pass
#include "gl_context.h"
#include "preview_pass.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/render/probe_preview.h"
#include "probe/render/shader_sources.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using namespace probe::render::test;


// The CPU copy of blinnPhong (shaders/common.glsl).
glm::dvec3 blinnPhong(glm::dvec3 n, glm::dvec3 p, glm::dvec3 viewDir, const PointLight& light) {
    const glm::dvec3 toLight = light.position - p;
    const double distance2 = glm::dot(toLight, toLight);
    const glm::dvec3 l = toLight / std::sqrt(distance2);
    const double cosTheta = glm::dot(n, l);
    if (cosTheta <= 0.0) return glm::dvec3(0.0);
    const glm::dvec3 h = glm::normalize(l + viewDir);
    const double lobe = (light.hardness + 8.0) / (8.0 * std::numbers::pi) * std::pow(std::max(glm::dot(n, h), 0.0), light.hardness);
    return light.intensity * (cosTheta / distance2) * (1.0 / std::numbers::pi + light.specular * lobe);
}

// The light term of one sphere pixel, before exposure.
glm::dvec3 lightTerm(const PreviewLighting& lighting, glm::dvec3 n) {
    return lighting.pointLight ? blinnPhong(n, n, glm::dvec3(0, 0, 1), lighting.light) : glm::dvec3(0.0);
}

// What the contract puts at a sphere pixel with the lighting on: 2^EV (s E/pi + ambient + light).
glm::dvec3 expectedRadiance(const IrradianceMatrices& M, const PreviewLighting& lighting, double ev, glm::dvec3 n) {
    return std::exp2(ev) * (lighting.envStrength * evaluateIrradiance(M, n) / std::numbers::pi + lighting.ambient + lightTerm(lighting, n));
}

PreviewLighting sampleLighting() {
    PreviewLighting lighting;
    lighting.envStrength = 0.5;
    lighting.ambient = {0.01, 0.02, 0.03};
    lighting.pointLight = true;
    lighting.light.position = {2.0, 1.5, 3.0};
    lighting.light.intensity = {8.0, 6.0, 4.0};
    lighting.light.specular = {0.6, 0.5, 0.4};
    lighting.light.hardness = 40.0;
    return lighting;
}

// Requests covering every path of the light-off shader: sizes, exposures, both tone maps,
// background on and off, PNG and float output.
std::vector<PreviewRequest> lightOffRequests() {
    auto environment = std::make_shared<Image>(probeImage(Layout::Equirect, 64, 32, [](glm::dvec3 d) {
        return spotRadiance(glm::normalize(glm::dvec3(-0.5, 0.6, -0.6)), d);
    }));
    std::vector<PreviewRequest> requests;
    for (Output output : {Output::Png, Output::LinearFloat}) {
        for (Tonemap tonemap : {Tonemap::None, Tonemap::Aces}) {
            for (bool background : {false, true}) {
                PreviewRequest r;
                r.matrices = irradianceMatrices(syntheticRadiance());
                r.size = background ? 57 : 64;
                r.exposureEv = tonemap == Tonemap::Aces ? 1.75 : -0.5 + (background ? 2.0 : 0.0);
                r.tonemap = tonemap;
                r.background = background;
                if (background) {
                    r.backgroundEquirect = environment;
                    r.backgroundKey = "spot";
                }
                r.output = output;
                requests.push_back(r);
            }
        }
    }
    return requests;
}

bool sameResult(const RenderResult& a, const RenderResult& b) {
    return a.ok() && b.ok() && a.png == b.png && a.rgba.size() == b.rgba.size() &&
           std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
}

TEST(LightOff, BitIdenticalToTheShaderWithoutLights) {
    std::string error;
    auto context = detail::GlContext::createCurrent(detail::sharedDisplay(EglPlatform::Auto), error);
    ASSERT_TRUE(context) << error;
    const std::filesystem::path oracle(PROBE_RENDER_ORACLE_DIR);
    const std::string before = assembleShader(readText(oracle / "preview_before_light.frag"),
                                              readText(oracle / "common_before_light.glsl"));
    ASSERT_NE(before.find("uLinearOutput"), std::string::npos) << "oracle/ is missing";
    ASSERT_EQ(before.find("uLighting"), std::string::npos) << "the oracle must be the shader without lights";
    auto old = detail::PreviewPass::create(4, 1, error, before);
    ASSERT_TRUE(old) << error;
    auto current = detail::PreviewPass::create(4, 1, error);
    ASSERT_TRUE(current) << error;
    for (const PreviewRequest& request : lightOffRequests()) {
        ASSERT_EQ(validatePreviewRequest(request), "");
        const RenderResult a = old->render(request);
        const RenderResult b = current->render(request);
        ASSERT_TRUE(a.ok()) << a.error;
        EXPECT_TRUE(sameResult(a, b)) << "size " << request.size << " tonemap " << tonemapName(request.tonemap)
                                      << " background " << request.background << " float "
                                      << (request.output == Output::LinearFloat);
        // And through the renderer's own threads (PNG level 1, as here).
        EXPECT_TRUE(sameResult(a, renderOk(request))) << "renderer, size " << request.size;
    }
}

TEST(LightOff, OmittedAndNeutralLightParametersGiveTheSameBytes) {
    const QueryPairs base{{"size", "48"}, {"exposure", "0.5"}};
    const PreviewParams omitted = parsePreviewParams(base);
    EXPECT_FALSE(omitted.lighting.on());
    const std::string key = canonicalPreviewParams(omitted);
    EXPECT_EQ(key, "size=48&exposure=0.5&tonemap=none&background=0") << "light-off keys are the four plain parameters";
    const PreviewRequest reference = makePreviewRequest(irradianceMatrices(syntheticRadiance()), 0.0, omitted);
    const RenderResult expected = renderOk(reference);
    for (const QueryPairs& extra : std::vector<QueryPairs>{
             {{"light", "off"}},
             {{"env_strength", "1"}, {"ambient", "0"}},
             {{"ambient", "0,0,0"}, {"intensity", "5"}, {"specular", "1"}, {"hardness", "8"}},  // no light: unread
             {{"light", "0,0,3"}, {"light", "off"}}}) {
        QueryPairs query = base;
        query.insert(query.end(), extra.begin(), extra.end());
        const PreviewParams params = parsePreviewParams(query);
        EXPECT_FALSE(params.lighting.on()) << extra[0].first;
        EXPECT_EQ(canonicalPreviewParams(params), key);
        const RenderResult r = renderOk(makePreviewRequest(irradianceMatrices(syntheticRadiance()), 0.0, params));
        EXPECT_TRUE(sameResult(expected, r)) << extra[0].first << "=" << extra[0].second;
    }
}

TEST(PointLight, FloatReadbackMatchesTheCpuBlinnPhongToOneInTenThousand) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    const PreviewLighting lighting = sampleLighting();
    const int size = 96;
    const double ev = 0.5;
    PreviewRequest request;
    request.matrices = M;
    request.size = size;
    request.exposureEv = ev;
    request.lighting = lighting;
    request.output = Output::LinearFloat;
    const RenderResult lit = renderOk(request);
    ASSERT_TRUE(lit.ok());
    double worst = 0.0, brightest = 0.0;
    int highlightColumn = 0, highlightRow = 0;
    for (int row = 0; row < size; ++row) {
        for (int column = 0; column < size; ++column) {
            const glm::dvec2 p = pixelPosition(column, row, size);
            if (glm::dot(p, p) > 1.0 - 1e-3) continue;  // at the rim dz/dp blows float error up
            const glm::dvec3 n = sphereNormal(p);
            const glm::dvec3 expected = expectedRadiance(M, lighting, ev, n);
            const float* px = floatPixel(lit, column, row);
            for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(px[k] - expected[k]) / expected[k]);
            if (const double s = lightTerm(lighting, n).g; s > brightest) {
                brightest = s;
                highlightColumn = column;
                highlightRow = row;
            }
        }
    }
    EXPECT_LT(worst, 1e-4) << "largest relative difference over the sphere";

    // The light's own contribution at the highlight: lit minus the same lighting without the light.
    request.lighting.pointLight = false;
    const RenderResult unlit = renderOk(request);
    ASSERT_TRUE(unlit.ok());
    const glm::dvec3 n = sphereNormal(pixelPosition(highlightColumn, highlightRow, size));
    const glm::dvec3 light = std::exp2(ev) * lightTerm(lighting, n);
    const glm::dvec3 rest = expectedRadiance(M, lighting, ev, n) - light;
    ASSERT_GT(light.g, 2.0 * rest.g) << "the light should dominate its highlight, to measure it";
    const float* a = floatPixel(lit, highlightColumn, highlightRow);
    const float* b = floatPixel(unlit, highlightColumn, highlightRow);
    for (int k = 0; k < 3; ++k) {
        // Tolerance: 1e-4 of the light plus the float rounding of the total it was taken from.
        EXPECT_NEAR(a[k] - b[k], light[k], 1e-4 * light[k] + 2e-7 * a[k])
            << "channel " << k << " at pixel " << highlightColumn << "," << highlightRow;
    }
    // Where the light is below the horizon (left and lower rim: the light is at +x +y +z), nothing changes.
    const int column = 10, row = 60;
    ASSERT_LT(glm::dot(sphereNormal(pixelPosition(column, row, size)),
                       lighting.light.position - sphereNormal(pixelPosition(column, row, size))), 0.0);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(floatPixel(lit, column, row)[k], floatPixel(unlit, column, row)[k]);
}

// three.js ACESFilmicToneMapping (Hill's fit, 1/0.6 pre-scale), as preview_test's oracle.
glm::dvec3 aces(glm::dvec3 c) {
    const glm::dmat3 input(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777);
    const glm::dmat3 output(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602);
    const glm::dvec3 v = input * (glm::max(c, 0.0) / 0.6);
    const glm::dvec3 fit = (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081);
    return glm::clamp(output * fit, 0.0, 1.0);
}

TEST(PointLight, PngMatchesTheCpuWithinOneStepOf255) {
    const IrradianceMatrices M = irradianceMatrices(syntheticRadiance());
    const PreviewLighting lighting = sampleLighting();
    const int size = 80;
    const double ev = 0.25;
    for (Tonemap tonemap : {Tonemap::None, Tonemap::Aces}) {
        PreviewRequest request;
        request.matrices = M;
        request.size = size;
        request.exposureEv = ev;
        request.tonemap = tonemap;
        request.lighting = lighting;
        const RenderResult result = renderOk(request);
        ASSERT_TRUE(result.ok());
        const Rgba8 image = decodePng(result.png);
        int worst = 0, lit = 0;
        for (int row = 0; row < size; ++row) {
            for (int column = 0; column < size; ++column) {
                const glm::dvec2 p = pixelPosition(column, row, size);
                if (glm::dot(p, p) > 1.0 - 1e-5) continue;
                const glm::dvec3 n = sphereNormal(p);
                const glm::dvec3 value = expectedRadiance(M, lighting, ev, n);
                if (lightTerm(lighting, n).g > 0.05) ++lit;
                const glm::dvec3 mapped = tonemap == Tonemap::Aces ? aces(value) : value;
                for (int k = 0; k < 3; ++k) {
                    const int expected = int(std::lround(255.0 * srgbEncode(mapped[k])));
                    worst = std::max(worst, std::abs(int(image.at(column, row)[k]) - expected));
                }
            }
        }
        if (const char* folder = std::getenv("PROBE_RENDER_DUMP")) {  // for a look
            std::ofstream(std::filesystem::path(folder) / ("point_light_" + std::string(tonemapName(tonemap)) + ".png"),
                          std::ios::binary)
                .write(reinterpret_cast<const char*>(result.png.data()), std::streamsize(result.png.size()));
        }
        EXPECT_GT(lit, size * size / 8) << "the light should reach a good part of the sphere";
        EXPECT_LE(worst, 1) << tonemapName(tonemap) << ": largest difference in 1/255 steps";
    }
}

TEST(PointLight, LightsTheSideOfTheSphereItIsOn) {
    // E = 0: only the light. At +X in the preview's world the right half is lit, the left dark.
    PreviewRequest request;
    request.size = 33;
    request.lighting.pointLight = true;
    request.lighting.light.position = {4.0, 0.0, 0.0};
    request.lighting.light.specular = glm::dvec3(0.0);
    request.lighting.light.intensity = glm::dvec3(64.0);
    request.output = Output::LinearFloat;
    const RenderResult r = renderOk(request);
    ASSERT_TRUE(r.ok());
    const int mid = 16;
    EXPECT_EQ(floatPixel(r, 3, mid)[0], 0.0f) << "left: -X faces away";
    EXPECT_GT(floatPixel(r, 29, mid)[0], 0.5f) << "right: +X faces the light";
    EXPECT_EQ(floatPixel(r, mid, mid)[0], 0.0f) << "centre: n = +Z, the light at the horizon";
    // Above the camera (+Y) lights the top.
    request.lighting.light.position = {0.0, 4.0, 0.0};
    const RenderResult top = renderOk(request);
    EXPECT_GT(floatPixel(top, mid, 3)[1], 0.5f);
    EXPECT_EQ(floatPixel(top, mid, 29)[1], 0.0f);
}

TEST(PreviewParams, ParsesTheLightsAndKeysThemOnlyWhenOn) {
    const PreviewParams p = parsePreviewParams({{"light", "2,+1.5,3"}, {"intensity", "8,6,4"}, {"specular", "0.25"},
                                                {"hardness", "40"}, {"ambient", "0.01,0.02,0.03"},
                                                {"env_strength", "0.5"}, {"exposure", "auto"}});
    EXPECT_TRUE(p.lighting.on());
    EXPECT_TRUE(p.lighting.pointLight);
    EXPECT_EQ(p.lighting.light.position, glm::dvec3(2.0, 1.5, 3.0));
    EXPECT_EQ(p.lighting.light.intensity, glm::dvec3(8.0, 6.0, 4.0));
    EXPECT_EQ(p.lighting.light.specular, glm::dvec3(0.25));
    EXPECT_EQ(p.lighting.light.hardness, 40.0);
    EXPECT_EQ(p.lighting.ambient, glm::dvec3(0.01, 0.02, 0.03));
    EXPECT_EQ(p.lighting.envStrength, 0.5);
    EXPECT_TRUE(p.autoExposure);
    EXPECT_EQ(canonicalPreviewParams(p),
              "size=256&exposure=auto&tonemap=none&background=0&light=2,1.5,3&intensity=8,6,4"
              "&specular=0.25,0.25,0.25&hardness=40&ambient=0.01,0.02,0.03&env_strength=0.5");
    // Defaults of the light's own parameters, spelled out once the light is on.
    EXPECT_EQ(canonicalPreviewParams(parsePreviewParams({{"light", "0,0,-3"}})),
              "size=256&exposure=auto&tonemap=none&background=0&light=0,0,-3&intensity=1,1,1"
              "&specular=0.5,0.5,0.5&hardness=32&ambient=0,0,0&env_strength=1");
    // Ambient or env_strength alone turn the lighting on without a light.
    EXPECT_EQ(canonicalPreviewParams(parsePreviewParams({{"env_strength", "0"}})),
              "size=256&exposure=auto&tonemap=none&background=0&ambient=0,0,0&env_strength=0");
    EXPECT_EQ(canonicalPreviewParams(parsePreviewParams({{"ambient", "0.5"}, {"hardness", "3"}})),
              "size=256&exposure=auto&tonemap=none&background=0&ambient=0.5,0.5,0.5&env_strength=1");
    const PreviewRequest r = makePreviewRequest(IrradianceMatrices{}, 0.0, p);
    EXPECT_EQ(r.lighting.light.position, p.lighting.light.position);
    EXPECT_EQ(validatePreviewRequest(r), "");

    // The refused values, with their whole messages: preview_light_params_test.cpp.
}

TEST(PreviewRequest, LightingOutOfBoundsIsABadRequest) {
    PreviewRequest request;
    request.size = 8;
    request.lighting.pointLight = true;
    request.lighting.light.position = {0.0, 0.0, 0.5};
    EXPECT_NE(validatePreviewRequest(request), "");
    const RenderResult r = sharedRenderer().renderNow(request);
    EXPECT_EQ(r.status, RenderStatus::BadRequest) << r.error;
    request.lighting.light.position = {0.0, 0.0, 3.0};
    request.lighting.light.hardness = 0.0;  // pow(0, 0) is undefined in GLSL
    EXPECT_NE(validatePreviewRequest(request), "");
    request.lighting.light.hardness = 1.0;
    request.lighting.envStrength = std::nan("");
    EXPECT_NE(validatePreviewRequest(request), "");
    request.lighting.envStrength = 1.0;
    EXPECT_EQ(validatePreviewRequest(request), "");
}

}  // namespace
}  // namespace probe::render
