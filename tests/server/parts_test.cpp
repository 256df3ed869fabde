// The smaller pieces of the server, without sockets: result bundles, static file resolution
// (no path escapes), Prometheus rendering, route labels, ids and part splitting.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "service/metrics.h"
#include "storage/result_bundle.h"
#include "service/service.h"
#include "http/route_table.h"
#include "http/static_files.h"

namespace fs = std::filesystem;
using namespace probe::server;

TEST(ResultBundle, FindsEachEntry) {
    std::string b = encodeBundle({{"json", "application/json", "{\"a\":1}\n"},
                                  {"glsl", "text/plain; charset=utf-8", "void f();\n"},
                                  {"empty", "text/plain", ""}});
    auto json = findInBundle(b, "json");
    ASSERT_TRUE(json);
    EXPECT_EQ(json->contentType, "application/json");
    EXPECT_EQ(json->body, "{\"a\":1}\n");
    auto glsl = findInBundle(b, "glsl");
    ASSERT_TRUE(glsl);
    EXPECT_EQ(glsl->contentType, "text/plain; charset=utf-8");
    EXPECT_EQ(glsl->body, "void f();\n");
    EXPECT_TRUE(findInBundle(b, "empty"));
    EXPECT_FALSE(findInBundle(b, "unity"));
    EXPECT_FALSE(findInBundle(b.substr(0, b.size() - 1), "json"));
    EXPECT_FALSE(findInBundle("garbage", "json"));
}

TEST(StaticFiles, ServesWebAndShadersWithoutEscapes) {
    std::string tmpl = (fs::temp_directory_path() / "probe-static-XXXXXX").string();
    fs::path root = mkdtemp(tmpl.data());
    fs::create_directories(root / "web" / "js");
    fs::create_directories(root / "shaders");
    std::ofstream(root / "web" / "index.html") << "<html>";
    std::ofstream(root / "web" / "js" / "app.js") << "export {}";
    std::ofstream(root / "shaders" / "sphere.frag") << "void main(){}";
    std::ofstream(root / "secret.txt") << "secret";
    fs::create_symlink(root / "secret.txt", root / "web" / "link.txt");
    StaticFiles files(root);
    EXPECT_TRUE(files.hasPage());

    auto index = files.resolve("/");
    ASSERT_TRUE(index);
    EXPECT_EQ(index->path.filename(), "index.html");
    EXPECT_EQ(index->contentType, "text/html; charset=utf-8");
    ASSERT_TRUE(files.resolve("/js/app.js"));
    EXPECT_EQ(files.resolve("/js/app.js")->contentType, "text/javascript; charset=utf-8");
    ASSERT_TRUE(files.resolve("/shaders/sphere.frag"));
    EXPECT_FALSE(files.resolve("/js/"));  // a folder without index.html

    for (const char* bad : {"/../secret.txt", "/js/../../secret.txt", "/shaders/../secret.txt",
                            "/./index.html", "//etc/passwd", "/..", "/link.txt",
                            "/js\\..\\..\\secret.txt", "/missing.html", "relative", ""})
        EXPECT_FALSE(files.resolve(bad)) << bad;
    EXPECT_FALSE(StaticFiles(fs::path()).resolve("/"));
    EXPECT_EQ(StaticFiles::findRoot({root / "nowhere", root}), fs::canonical(root));
    EXPECT_EQ(StaticFiles::findRoot({root / "nowhere"}), fs::path());
    fs::remove_all(root);
}

TEST(Metrics, PrometheusText) {
    Metrics m;
    m.inc("probe_http_requests_total", {{"route", "/healthz"}, {"method", "GET"}, {"status", "200"}});
    m.inc("probe_http_requests_total", {{"route", "/healthz"}, {"method", "GET"}, {"status", "200"}});
    m.observe("probe_http_request_duration_seconds", {{"route", "/healthz"}}, 0.003);
    m.observe("probe_http_request_duration_seconds", {{"route", "/healthz"}}, 100.0);
    m.inc("probe_computations_total", {{"outcome", "ok"}});
    EXPECT_EQ(m.counter("probe_computations_total", {{"outcome", "ok"}}), 1.0);
    const std::string text = m.render({{"probe_cache_bytes", MetricType::Gauge, "Bytes.",
                                        {{"tier", "memory"}}, 123},
                                       {"probe_cache_bytes", MetricType::Gauge, "",
                                        {{"tier", "disk"}}, 456}});
    EXPECT_NE(text.find("# TYPE probe_http_requests_total counter"), std::string::npos);
    EXPECT_NE(text.find("probe_http_requests_total{route=\"/healthz\",method=\"GET\",status=\"200\"} 2"),
              std::string::npos);
    EXPECT_NE(text.find("probe_http_request_duration_seconds_bucket{route=\"/healthz\",le=\"0.0025\"} 0"),
              std::string::npos);
    EXPECT_NE(text.find("probe_http_request_duration_seconds_bucket{route=\"/healthz\",le=\"0.005\"} 1"),
              std::string::npos);
    EXPECT_NE(text.find("probe_http_request_duration_seconds_bucket{route=\"/healthz\",le=\"+Inf\"} 2"),
              std::string::npos);
    EXPECT_NE(text.find("probe_http_request_duration_seconds_count{route=\"/healthz\"} 2"),
              std::string::npos);
    EXPECT_NE(text.find("# TYPE probe_cache_bytes gauge\nprobe_cache_bytes{tier=\"memory\"} 123\n"
                        "probe_cache_bytes{tier=\"disk\"} 456\n"),
              std::string::npos);
}

TEST(Metrics, RouteLabelsAreBounded) {
    EXPECT_EQ(routeLabel("/v1/probes"), "/v1/probes");
    EXPECT_EQ(routeLabel("/v1/probes/abc"), "/v1/probes/{id}");
    EXPECT_EQ(routeLabel("/v1/probes/abc/preview.png"), "/v1/probes/{id}/preview.png");
    EXPECT_EQ(routeLabel("/healthz"), "/healthz");
    EXPECT_EQ(routeLabel("/v1/other/x"), "other");
    EXPECT_EQ(routeLabel("/index.html"), "static");
}

TEST(ServiceIds, IdsAndParts) {
    EXPECT_TRUE(ProbeService::validId(std::string(64, 'a')));
    EXPECT_FALSE(ProbeService::validId(std::string(64, 'A')));
    EXPECT_FALSE(ProbeService::validId(std::string(63, 'a')));
    EXPECT_FALSE(ProbeService::validId("../../etc/passwd"));
    auto parts = splitParts("aabbbc", {2, 3, 1});
    ASSERT_EQ(parts.size(), 3u);
    EXPECT_EQ(parts[1], "bbb");
    EXPECT_TRUE(splitParts("aabbbc", {2, 3}).empty());
    EXPECT_TRUE(splitParts("aab", {2, 3}).empty());
}
