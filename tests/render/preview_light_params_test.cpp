// The light parameters of preview.png against the table both parsers share
// (tests/fixtures/preview_light_params.json; the page's copy, web/lighting-params.js, is run
// through the same table by tests/web/page_test.mjs): every accepted query gives the lights the
// table names, every refused key=value is a BadParameter with the table's whole message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "probe/render/probe_preview.h"
#include "render_test_support.h"

namespace probe::render {
namespace {

using nlohmann::json;
using namespace probe::render::test;

json fixture() {
    const std::filesystem::path path = PROBE_LIGHT_PARAMS_FIXTURE;
    std::ifstream in(path);
    if (!in) {
        ADD_FAILURE() << "cannot read " << path;
        return json::object();
    }
    return json::parse(in);
}

QueryPairs queryOf(const json& pairs) {
    QueryPairs query;
    for (const json& pair : pairs)
        query.emplace_back(pair.at(0).get<std::string>(), pair.at(1).get<std::string>());
    return query;
}

glm::dvec3 vec3Of(const json& v) {
    return {v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>()};
}

TEST(PreviewLightParams, AcceptedQueriesGiveTheTablesLights) {
    const json table = fixture();
    ASSERT_GE(table.value("accepted", json::array()).size(), 10u);
    for (const json& c : table.at("accepted")) {
        SCOPED_TRACE(c.at("why").get<std::string>() + ": " + c.at("query").dump());
        const json& want = c.at("lighting");
        const PreviewLighting l = parsePreviewParams(queryOf(c.at("query"))).lighting;
        EXPECT_EQ(l.pointLight, want.at("point_light").get<bool>());
        EXPECT_EQ(l.light.position, vec3Of(want.at("position")));
        EXPECT_EQ(l.light.intensity, vec3Of(want.at("intensity")));
        EXPECT_EQ(l.light.specular, vec3Of(want.at("specular")));
        EXPECT_EQ(l.light.hardness, want.at("hardness").get<double>());
        EXPECT_EQ(l.ambient, vec3Of(want.at("ambient")));
        EXPECT_EQ(l.envStrength, want.at("env_strength").get<double>());
    }
}

TEST(PreviewLightParams, RefusedValuesAreBadParametersInTheTablesWords) {
    const json table = fixture();
    ASSERT_GE(table.value("refused", json::array()).size(), 20u);
    for (const json& c : table.at("refused")) {
        const std::string key = c.at("key").get<std::string>(),
                          value = c.at("value").get<std::string>();
        SCOPED_TRACE(c.at("why").get<std::string>() + ": " + key + "=" + value);
        EXPECT_EQ(previewParamRefusal({{key, value}}), c.at("message").get<std::string>());
    }
}

}  // namespace
}  // namespace probe::render
