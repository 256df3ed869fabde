// sun=1 in the exports (core/exports.h, document/exports_format.h): each holds the residual SH
// and its tool's directional light, with the light's numbers read back as the tool reads them.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <regex>

#include "export_json.h"
#include "export_support.h"
#include "probe/document.h"
#include "probe/exports.h"
#include "probe/exports_format.h"
#include "probe/irradiance.h"

namespace probe {
namespace {

using nlohmann::json;
using std::numbers::pi;

using testing::row3;
using testing::kExportId;

// A colourful probe with one very bright texel: a sun for sun=1.
ProbeResult sunny(Frame frame, double rotate = 0.0) {
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.frame = frame;
    o.sun = true;
    o.rotateDegrees = rotate;
    return analyzeImage(testing::colourfulEquirect(40, 9, 2e5f), o);
}

// The quaternion [x, y, z, w] applied to v.
glm::dvec3 rotate(const json& q, glm::dvec3 v) {
    const glm::dvec3 u(q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
    const double w = q[3].get<double>();
    return v + 2.0 * glm::cross(u, glm::cross(u, v) + w * v);
}

class SunExports : public ::testing::TestWithParam<Frame> {};

TEST_P(SunExports, FindTheSunOfTheTestProbe) {
    const ProbeResult r = sunny(GetParam());
    ASSERT_TRUE(r.sun && r.sun->sun) << (r.sun ? r.sun->reason : "no report");
}

TEST_P(SunExports, ThreeJsHoldsADirectionalLightAndTheResidualProbe) {
    const ProbeResult r = sunny(GetParam());
    const json j = json::parse(renderExport(r, kExportId, ExportFormat::ThreeJs).body);
    const Sun& sun = *r.sun->sun;
    const glm::dvec3 d = fromPaperFrame(fromPaperFrame(sun.direction, r.frame), Frame::ThreeJs);
    EXPECT_EQ(j.at("object").at("type"), "Group");
    const json& children = j.at("object").at("children");
    ASSERT_EQ(children.size(), 2u);
    EXPECT_EQ(children[0].at("type"), "LightProbe");
    EXPECT_EQ(children[1].at("type"), "DirectionalLight");
    EXPECT_EQ(children[1].at("castShadow"), true);
    const json& m = children[1].at("matrix");
    EXPECT_LT(glm::length(glm::dvec3(m[12], m[13], m[14]) - d), 1e-12);
    EXPECT_LT(
        glm::length(row3(j.at("sun").at("color")) * j.at("sun").at("intensity").get<double>() -
                    sun.irradiance),
        1e-12 * glm::length(sun.irradiance));
    // The LightProbe's sh is the residual's, in three.js's frame.
    const RadianceSH residual = toFrame(toFrame(r.sun->residual, r.frame), Frame::ThreeJs);
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(j.at("sh")[3 * k + c].get<double>(), residual.L[k][c], 1e-12);
}

TEST_P(SunExports, GltfHasAPunctualLightWhoseNodeLooksAwayFromTheSun) {
    const ProbeResult r = sunny(GetParam());
    const json j = json::parse(renderExport(r, kExportId, ExportFormat::Gltf).body);
    EXPECT_EQ(j.at("extensionsUsed"),
              json::array({"EXT_lights_image_based", "KHR_lights_punctual"}));
    const json& light = j.at("extensions").at("KHR_lights_punctual").at("lights")[0];
    EXPECT_EQ(light.at("type"), "directional");
    const json& node = j.at("nodes")[0];
    EXPECT_EQ(node.at("extensions").at("KHR_lights_punctual").at("light"), 0);
    EXPECT_EQ(j.at("scenes")[0].at("nodes"), json::array({0}));
    // The light shines along the node's -Z: toward -direction, the glTF frame being threejs.
    const glm::dvec3 d =
        fromPaperFrame(fromPaperFrame(r.sun->sun->direction, r.frame), Frame::ThreeJs);
    EXPECT_LT(glm::length(rotate(node.at("rotation"), {0, 0, -1}) + d), 1e-12);
    EXPECT_LT(glm::length(row3(light.at("color")) * light.at("intensity").get<double>() -
                          r.sun->sun->irradiance),
              1e-12 * glm::length(r.sun->sun->irradiance));
}

TEST_P(SunExports, UnityLightIsIrradianceOverPiAlongMinusTheDirection) {
    const ProbeResult r = sunny(GetParam());
    const json j = json::parse(renderExport(r, kExportId, ExportFormat::Unity).body);
    const glm::dvec3 t =
        fromPaperFrame(fromPaperFrame(r.sun->sun->direction, r.frame), Frame::ThreeJs);
    const glm::dvec3 u(t.x, t.y, -t.z);  // unity = threejs (x, y, -z)
    EXPECT_LT(glm::length(row3(j.at("sun").at("forward")) + u), 1e-12);
    EXPECT_LT(
        glm::length(row3(j.at("sun").at("color")) * j.at("sun").at("intensity").get<double>() -
                    r.sun->sun->irradiance / pi),
        1e-12 * glm::length(r.sun->sun->irradiance));
}

TEST_P(SunExports, GlslHasTheResidualAndTheSunConstantsInTheRequestedFrame) {
    const ProbeResult r = sunny(GetParam());
    const std::string glsl = renderExport(r, kExportId, ExportFormat::Glsl).body;
    const std::regex constant(
        R"(const highp vec3 (sunDirection|sunIrradiance) = vec3\(([^,]+), ([^,]+), ([^)]+)\);)");
    int found = 0;
    for (std::sregex_iterator it(glsl.begin(), glsl.end(), constant), end; it != end;
         ++it, ++found) {
        const glm::dvec3 v(std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4]));
        const glm::dvec3 want =
            (*it)[1] == "sunDirection" ? r.sun->sun->direction : r.sun->sun->irradiance;
        EXPECT_LT(glm::length(v - want), 1e-7 * glm::length(want)) << (*it)[1];
    }
    EXPECT_EQ(found, 2);
    // probeIrradiance's matrices are the residual's.
    const GlslExport e = glslExport(toFrame(r.sun->residual, r.frame), r.frame);
    EXPECT_NE(glsl.find(glslSource(e, kExportId).substr(0, 200)), std::string::npos);
}

TEST_P(SunExports, FilamentSunTravelsAwayFromTheSunBesideTheResidual) {
    const ProbeResult r = sunny(GetParam());
    const json j = json::parse(renderExport(r, kExportId, ExportFormat::Filament).body);
    const json& sun = j.at("sun");
    EXPECT_EQ(sun.at("type"), "SUN");
    const glm::dvec3 t =
        fromPaperFrame(fromPaperFrame(r.sun->sun->direction, r.frame), Frame::ThreeJs);
    EXPECT_LT(glm::length(row3(sun.at("direction")) + t), 1e-12);  // filament = threejs
    EXPECT_LT(glm::length(row3(sun.at("toward_sun")) - t), 1e-12);
    EXPECT_LT(glm::length(row3(sun.at("color")) * sun.at("intensity").get<double>() -
                          r.sun->sun->irradiance),
              1e-12 * glm::length(r.sun->sun->irradiance));
    EXPECT_EQ(row3(sun.at("illuminance")), row3(sun.at("color")) * sun.at("intensity").get<double>());
    // irradiance_sh is the residual's.
    const FilamentExport residual = filamentExport(toFrame(r.sun->residual, r.frame));
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(j.at("irradiance_sh")[3 * k + c].get<double>(), residual.irradiance[k][c], 1e-12);
}

TEST_P(SunExports, DocumentHasSunResidualAndBothErrors) {
    const ProbeResult r = sunny(GetParam(), 30.0);
    const json doc = probeDocument(r, kExportId);
    EXPECT_LT(glm::length(row3(doc.at("sun").at("direction")) - r.sun->sun->direction), 1e-15);
    for (const char* key : {"irradiance", "solid_angle", "angular_radius_deg", "texels"})
        EXPECT_TRUE(doc.at("sun").contains(key)) << key;
    EXPECT_EQ(doc.at("residual").at("coefficients").size(), 9u);
    EXPECT_EQ(doc.at("residual").at("matrices").at("r").size(), 16u);
    const json& stats = doc.at("stats").at("sun");
    EXPECT_EQ(stats.at("found"), true);
    EXPECT_LT(stats.at("errors").at("sun_plus_residual").at("max").get<double>(),
              stats.at("errors").at("sh_only").at("max").get<double>());
    EXPECT_EQ(doc.at("rotation").at("degrees"), 30.0);
}

INSTANTIATE_TEST_SUITE_P(BothFrames, SunExports, ::testing::Values(Frame::ThreeJs, Frame::Paper),
                         [](const auto& p) { return std::string(frameName(p.param)); });

TEST(SunExportsNone, SayWhyAndHoldTheFullProbe) {
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.sun = true;
    const ProbeResult r = analyzeImage(testing::colourfulEquirect(), o);
    ASSERT_TRUE(r.sun && !r.sun->sun);
    const json doc = probeDocument(r, kExportId);
    EXPECT_TRUE(doc.at("sun").is_null());
    EXPECT_NE(doc.at("stats").at("sun").at("reason").get<std::string>().find("no_dominant_light"),
              std::string::npos);
    const json three = json::parse(renderExport(r, kExportId, ExportFormat::ThreeJs).body);
    EXPECT_TRUE(three.at("sun").is_null());
    EXPECT_EQ(three.at("object").at("type"), "LightProbe");
    const json gltf = json::parse(renderExport(r, kExportId, ExportFormat::Gltf).body);
    EXPECT_FALSE(gltf.at("extensions").contains("KHR_lights_punctual"));
    const json filament = json::parse(renderExport(r, kExportId, ExportFormat::Filament).body);
    EXPECT_TRUE(filament.at("sun").is_null());
    EXPECT_EQ(filament.at("sun_reason"), r.sun->reason);
    EXPECT_EQ(filament.at("irradiance_sh"),
              json::parse(renderExport(testing::analyze(testing::colourfulEquirect(), Frame::ThreeJs), kExportId,
                                       ExportFormat::Filament).body).at("irradiance_sh"));
}

TEST(SunExportsNone, WithoutSunTheExportsAreUnchanged) {
    ProbeOptions o;
    o.layout = Layout::Equirect;
    const ProbeResult r = analyzeImage(testing::colourfulEquirect(40, 9, 2e5f), o);
    const json doc = probeDocument(r, kExportId);
    EXPECT_FALSE(doc.contains("sun"));
    EXPECT_FALSE(doc.contains("residual"));
    EXPECT_FALSE(doc.contains("rotation"));
    EXPECT_FALSE(doc.at("stats").contains("sun"));
    EXPECT_EQ(json::parse(renderExport(r, kExportId, ExportFormat::ThreeJs).body).at("object").at("type"),
              "LightProbe");
}

}  // namespace
}  // namespace probe
