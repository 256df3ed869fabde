// document/exports_format.h: the served bytes parse back, carry the numbers of core's exports,
// and evaluate with each tool's formula to our E(n); `format` is parsed in one place.
#include "probe/exports_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <regex>

#include "export_json.h"
#include "export_support.h"
#include "probe/document.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/params.h"

namespace probe {
namespace {

using nlohmann::json;
using std::numbers::pi;
using testing::analyze;
using testing::colourfulEquirect;
using testing::normals26;
using testing::RelativeError;

using testing::row3;
using testing::row4;
using testing::kExportId;

glm::dvec3 ourIrradiance(const ProbeResult& r, Frame frame, glm::dvec3 n) {
    return evaluateIrradiance(toFrame(paperRadiance(r), frame), n);  // eq. 11
}


TEST(ExportFormat, NamesRoundTripAndParamsAcceptThem) {
    for (ExportFormat f : {ExportFormat::Json, ExportFormat::ThreeJs, ExportFormat::Unity,
                           ExportFormat::Gltf, ExportFormat::Glsl, ExportFormat::Filament}) {
        EXPECT_EQ(parseExportFormat(exportFormatName(f)), f);
        const std::string name(exportFormatName(f));
        EXPECT_EQ(parseParams({{"format", name}}).format, name);
    }
    EXPECT_EQ(parseExportFormat("JSON"), std::nullopt);
    try {
        parseParams({{"format", "xml"}});
        FAIL() << "format=xml accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::BadParameter);
        EXPECT_NE(std::string(e.what()).find("json|threejs|unity|gltf|glsl|filament"), std::string::npos) << e.what();
    }
    EXPECT_THROW(renderExport(analyze(colourfulEquirect(), Frame::ThreeJs), kExportId, std::string_view("xml")), Error);
}

TEST(ExportFormat, JsonIsTheProbeDocument) {
    const ProbeResult r = analyze(colourfulEquirect(), Frame::Paper);
    const ExportBody b = renderExport(r, kExportId, ExportFormat::Json);
    EXPECT_EQ(b.contentType, "application/json");
    EXPECT_EQ(json::parse(b.body), probeDocument(r, kExportId));
}

class ExportFormatTest : public ::testing::TestWithParam<Frame> {
protected:
    ProbeResult result = analyze(colourfulEquirect(21, 20, 300.0f), GetParam());
};

TEST_P(ExportFormatTest, ThreeJsIsALightProbeObjectWhoseIrradianceIsOurs) {
    const ExportBody b = renderExport(result, kExportId, ExportFormat::ThreeJs);
    EXPECT_EQ(b.contentType, "application/json");
    const json j = json::parse(b.body);
    const json& object = j.at("object");
    EXPECT_EQ(object.at("type"), "LightProbe");
    EXPECT_TRUE(std::regex_match(object.at("uuid").get<std::string>(),
                                 std::regex("[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}")));
    EXPECT_EQ(object.at("intensity"), 1);
    ASSERT_EQ(object.at("sh").size(), 27u);
    EXPECT_EQ(object.at("sh"), j.at("sh"));
    EXPECT_EQ(j.at("probe").at("frame"), "threejs");
    // SphericalHarmonics3.fromArray(sh): coefficient i = sh[3i .. 3i+2]; getIrradianceAt as in three.js.
    const json& sh = j.at("sh");
    auto c = [&](int i) { return glm::dvec3(sh[3 * i].get<double>(), sh[3 * i + 1].get<double>(), sh[3 * i + 2].get<double>()); };
    RelativeError err;
    for (glm::dvec3 n : normals26()) {
        const double x = n.x, y = n.y, z = n.z;
        const glm::dvec3 E = c(0) * 0.886227 + c(1) * (2.0 * 0.511664 * y) + c(2) * (2.0 * 0.511664 * z) +
                             c(3) * (2.0 * 0.511664 * x) + c(4) * (2.0 * 0.429043 * x * y) +
                             c(5) * (2.0 * 0.429043 * y * z) + c(6) * (0.743125 * z * z - 0.247708) +
                             c(7) * (2.0 * 0.429043 * x * z) + c(8) * (0.429043 * (x * x - y * y));
        err.add(E, ourIrradiance(result, Frame::ThreeJs, n));
    }
    EXPECT_LT(err.worst(), 1e-5);
    // Same probe, same bytes.
    EXPECT_EQ(renderExport(result, kExportId, ExportFormat::ThreeJs).body, b.body);
}

TEST_P(ExportFormatTest, UnityConstantsRunThroughShadeSH9GiveIrradianceOverPi) {
    const ExportBody b = renderExport(result, kExportId, ExportFormat::Unity);
    EXPECT_EQ(b.contentType, "application/json");
    const json j = json::parse(b.body);
    EXPECT_EQ(j.at("frame"), "unity");
    const char* names[7] = {"unity_SHAr", "unity_SHAg", "unity_SHAb", "unity_SHBr", "unity_SHBg", "unity_SHBb", "unity_SHC"};
    glm::dvec4 v[7];
    for (int i = 0; i < 7; ++i) v[i] = row4(j.at(names[i]));
    RelativeError err;
    for (glm::dvec3 u : normals26()) {
        // UnityCG.cginc ShadeSH9, linear colour space.
        const glm::dvec4 N(u, 1.0), vB(u.x * u.y, u.y * u.z, u.z * u.z, u.z * u.x);
        const double vC = u.x * u.x - u.y * u.y;
        const glm::dvec3 sh9(glm::dot(v[0], N) + glm::dot(v[3], vB) + v[6].x * vC,
                             glm::dot(v[1], N) + glm::dot(v[4], vB) + v[6].y * vC,
                             glm::dot(v[2], N) + glm::dot(v[5], vB) + v[6].z * vC);
        err.add(sh9, ourIrradiance(result, Frame::ThreeJs, {u.x, u.y, -u.z}) / pi);
    }
    EXPECT_LT(err.worst(), 1e-12);
    ASSERT_EQ(j.at("sphericalHarmonicsL2").size(), 9u);
}

TEST_P(ExportFormatTest, GltfFragmentDeclaresOneLightWithBabylonsReading) {
    const ExportBody b = renderExport(result, kExportId, ExportFormat::Gltf);
    const json j = json::parse(b.body);
    EXPECT_EQ(j.at("extensionsUsed"), json::array({"EXT_lights_image_based"}));
    EXPECT_EQ(j.at("scenes")[0].at("extensions").at("EXT_lights_image_based").at("light"), 0);
    const json& light = j.at("extensions").at("EXT_lights_image_based").at("lights")[0];
    EXPECT_EQ(light.at("intensity"), 1.0);
    EXPECT_EQ(light.at("rotation"), json::array({0.0, 0.0, 0.0, 1.0}));
    const json& E = light.at("irradianceCoefficients");
    ASSERT_EQ(E.size(), 9u);
    RelativeError err;
    for (glm::dvec3 n : normals26()) {
        // Babylon.js: SphericalHarmonics.FromArray, convertIrradianceToLambertianRadiance (/ pi),
        // then sum_k c_k SH3ylmBasisConstants[k] SH3ylmBasisTrigonometricTerms[k](w) = E(n)/pi
        // at the world normal w = (-x, y, z) where its glTF loader's __root__ puts glTF n.
        const double x = -n.x, y = n.y, z = n.z;
        const double Y[9] = {std::sqrt(1 / (4 * pi)),          -std::sqrt(3 / (4 * pi)) * y,
                             std::sqrt(3 / (4 * pi)) * z,      -std::sqrt(3 / (4 * pi)) * x,
                             std::sqrt(15 / (4 * pi)) * x * y, -std::sqrt(15 / (4 * pi)) * y * z,
                             std::sqrt(5 / (16 * pi)) * (3 * z * z - 1), -std::sqrt(15 / (4 * pi)) * x * z,
                             std::sqrt(15 / (16 * pi)) * (x * x - y * y)};
        glm::dvec3 radiance(0.0);
        for (int k = 0; k < 9; ++k) radiance += row3(E[k]) / pi * Y[k];
        err.add(radiance, ourIrradiance(result, Frame::ThreeJs, n) / pi);  // glTF frame = threejs
    }
    EXPECT_LT(err.worst(), 1e-12);
    EXPECT_EQ(light.at("extras").at("frame"), "babylon");
}

TEST_P(ExportFormatTest, GltfCoefficientsAreThePaperFramesWithCondonShortleySigns) {
    const json j = json::parse(renderExport(result, kExportId, ExportFormat::Gltf).body);
    const json& E = j.at("extensions")
                        .at("EXT_lights_image_based")
                        .at("lights")[0]
                        .at("irradianceCoefficients");
    const RadianceSH paper = toFrame(result.radiance, result.frame);
    const double A[3] = {pi, 2 * pi / 3, pi / 4};
    const double cs[9] = {1, -1, 1, -1, 1, -1, 1, -1, 1};
    for (int k = 0; k < 9; ++k) {
        const int l = k == 0 ? 0 : (k < 4 ? 1 : 2);
        const glm::dvec3 want = A[l] * cs[k] * paper.L[k];
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(row3(E[k])[c], want[c], 1e-12 * std::abs(want[c]) + 1e-15) << k;
    }
}

TEST_P(ExportFormatTest, GlslLiteralsParseBackToTheMatricesOfTheRequestedFrame) {
    const ExportBody b = renderExport(result, kExportId, ExportFormat::Glsl);
    EXPECT_EQ(b.contentType, "text/plain; charset=utf-8");
    EXPECT_NE(b.body.find("highp vec3 probeIrradiance(highp vec3 n) {"), std::string::npos);
    EXPECT_NE(b.body.find("frame " + std::string(frameName(result.frame))), std::string::npos);
    // const highp mat4 probeMatrixR = mat4(16 literals); column-major.
    const std::regex matrix(R"(const highp mat4 probeMatrix([RGB]) = mat4\(([^)]*)\);)");
    glm::dmat4 M[3];
    int found = 0;
    for (std::sregex_iterator it(b.body.begin(), b.body.end(), matrix), end; it != end; ++it, ++found) {
        const int channel = int(std::string("RGB").find((*it)[1].str()[0]));
        const std::string list = (*it)[2];
        const std::regex number(R"([-+0-9.eE]+)");
        int i = 0;
        for (std::sregex_iterator n(list.begin(), list.end(), number), e; n != e; ++n, ++i) {
            const std::string literal = n->str();
            EXPECT_NE(literal.find_first_of(".eE"), std::string::npos) << literal << " is not a float literal";
            ASSERT_LT(i, 16);
            M[channel][i / 4][i % 4] = std::stod(literal);
        }
        EXPECT_EQ(i, 16);
    }
    ASSERT_EQ(found, 3);
    RelativeError err;
    for (glm::dvec3 n : normals26()) {
        const glm::dvec4 v(n, 1.0);  // the function's body: dot(v, M * v) per channel
        const glm::dvec3 E(glm::dot(v, M[0] * v), glm::dot(v, M[1] * v), glm::dot(v, M[2] * v));
        err.add(E, evaluateIrradiance(result.radiance, n));  // eq. 11, in the result's own frame
    }
    EXPECT_LT(err.worst(), 1e-7);  // nine significant digits
}

// The body read as a Filament user reads it: irradiance_sh[3k .. 3k+2] is sh[k] of
// IndirectLight::Builder::irradiance(3, sh), evaluated with Filament's shader polynomial at a
// world (= threejs) normal; the document's threejs-frame matrices give E(n).
glm::dvec3 filamentShader(const json& v, glm::dvec3 n) {
    auto sh = [&](int k) { return glm::dvec3(v[3 * k].get<double>(), v[3 * k + 1].get<double>(), v[3 * k + 2].get<double>()); };
    const double x = n.x, y = n.y, z = n.z;
    return glm::max(sh(0) + sh(1) * y + sh(2) * z + sh(3) * x + sh(4) * (y * x) + sh(5) * (y * z) +
                        sh(6) * (3 * z * z - 1) + sh(7) * (z * x) + sh(8) * (x * x - y * y),
                    glm::dvec3(0.0));
}

// A column-major 3x3 (Filament's mat3f) applied to v.
glm::dvec3 columnMajorTimes(const json& m, glm::dvec3 v) {
    glm::dvec3 out(0.0);
    for (int column = 0; column < 3; ++column)
        for (int row = 0; row < 3; ++row) out[row] += m[3 * column + row].get<double>() * v[column];
    return out;
}

TEST_P(ExportFormatTest, FilamentIrradianceShThroughFilamentsShaderIsIrradianceOverPi) {
    const ExportBody b = renderExport(result, kExportId, ExportFormat::Filament);
    EXPECT_EQ(b.contentType, "application/json");
    const json j = json::parse(b.body);
    EXPECT_EQ(j.at("frame"), "filament");
    EXPECT_EQ(j.at("bands"), 3);
    EXPECT_EQ(j.at("intensity"), 1.0);
    EXPECT_EQ(j.at("exposure"), 1.0);
    EXPECT_EQ(j.at("rotation"), json::array({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}));
    ASSERT_EQ(j.at("irradiance_sh").size(), 27u);
    ASSERT_EQ(j.at("radiance_sh").size(), 27u);
    ProbeResult three = result;
    three.frame = Frame::ThreeJs;
    three.radiance = toFrame(paperRadiance(result), Frame::ThreeJs);
    const IrradianceMatrices M = irradianceMatrices(three.radiance);
    RelativeError err;
    for (glm::dvec3 n : normals26()) err.add(filamentShader(j.at("irradiance_sh"), n), evaluateIrradiance(M, n) / pi);
    EXPECT_LT(err.worst(), 1e-12);
    // radiance_sh: the threejs-frame radiance with (-1)^m.
    for (int k = 0; k < 9; ++k)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(j.at("radiance_sh")[3 * k + c].get<double>(),
                        ((k == 1 || k == 3 || k == 5 || k == 7) ? -1.0 : 1.0) * three.radiance.L[k][c], 1e-12);
    // Same probe, same bytes, whatever frame the result was computed in.
    EXPECT_EQ(renderExport(result, kExportId, ExportFormat::Filament).body, b.body);
}

// cmgen.rotation is R = makeRotationY(-90 degrees), column-major; the IndirectLight shows
// E(R^-1 n), which is what rotate=-90 (threejs frame) bakes into the coefficients.
TEST_P(ExportFormatTest, FilamentCmgenRotationIsRotateMinus90) {
    const json j = json::parse(renderExport(result, kExportId, ExportFormat::Filament).body);
    const json& cmgen = j.at("cmgen");
    EXPECT_EQ(cmgen.at("rotate"), -90);
    const json& R = cmgen.at("rotation");
    EXPECT_LT(glm::length(columnMajorTimes(R, {1, 0, 0}) - glm::dvec3(0, 0, 1)), 1e-15);   // +X -> +Z
    EXPECT_LT(glm::length(columnMajorTimes(R, {0, 0, 1}) - glm::dvec3(-1, 0, 0)), 1e-15);  // +Z -> -X
    ProbeOptions o;
    o.layout = Layout::Equirect;
    o.frame = Frame::ThreeJs;
    o.rotateDegrees = -90.0;
    const json turned = json::parse(
        renderExport(analyzeImage(colourfulEquirect(21, 20, 300.0f), o), kExportId, ExportFormat::Filament).body);
    RelativeError err;
    for (glm::dvec3 n : normals26()) {
        // R^-1 = R^T: the transpose's column-major product is the rows' dot products.
        const glm::dvec3 Rn = columnMajorTimes(R, {1, 0, 0}), Rm = columnMajorTimes(R, {0, 1, 0}),
                         Ro = columnMajorTimes(R, {0, 0, 1});
        const glm::dvec3 inverse(glm::dot(Rn, n), glm::dot(Rm, n), glm::dot(Ro, n));
        err.add(filamentShader(turned.at("irradiance_sh"), n), filamentShader(j.at("irradiance_sh"), inverse));
    }
    EXPECT_LT(err.worst(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(BothResultFrames, ExportFormatTest, ::testing::Values(Frame::ThreeJs, Frame::Paper),
                         [](const auto& p) { return std::string(frameName(p.param)); });

}  // namespace
}  // namespace probe
