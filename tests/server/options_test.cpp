// Command-line and environment options of probe-server.
#include <gtest/gtest.h>

#include <map>

#include "options.h"
#include "options_support.h"

using namespace probe::server;

namespace {
using probe::server::test_support::parse;
}  // namespace

TEST(Options, Defaults) {
    auto o = parse({});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.host, "127.0.0.1");
    EXPECT_EQ(o.options.port, 8080);
    EXPECT_EQ(o.options.cacheDir, "var/cache");
    EXPECT_FALSE(o.help);
    EXPECT_GE(httpThreads(o.options), 16u);
    EXPECT_GE(computeThreads(o.options), 1u);
}

TEST(Options, CommandLineBeatsProbeVariablesWhichBeatPort) {
    EXPECT_EQ(parse({}, {{"PORT", "9000"}}).options.port, 9000);
    EXPECT_EQ(parse({}, {{"PORT", "9000"}, {"PROBE_PORT", "9001"}}).options.port, 9001);
    EXPECT_EQ(parse({"--port", "9002"}, {{"PROBE_PORT", "9001"}}).options.port, 9002);
    EXPECT_EQ(parse({"--port=9003"}).options.port, 9003);
    auto o = parse({"--cache-dir", "/tmp/c", "--queue", "3", "--cache-mb", "0"},
                   {{"PROBE_MAX_UPLOAD_MB", "5"}, {"PROBE_HOST", "0.0.0.0"}});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.cacheDir, "/tmp/c");
    EXPECT_EQ(o.options.queue, 3u);
    EXPECT_EQ(o.options.cacheMb, 0u);
    EXPECT_EQ(o.options.maxUploadMb, 5u);
    EXPECT_EQ(o.options.host, "0.0.0.0");
}

TEST(Options, ErrorsAreOneLine) {
    for (auto args : std::vector<std::vector<std::string>>{{"--bogus"},
                                                           {"--port"},
                                                           {"--port", "http"},
                                                           {"--port", "70000"},
                                                           {"--threads", "0"},
                                                           {"--max-upload-mb", "-1"},
                                                           {"stray"},
                                                           {"--host="}}) {
        auto o = parse(args);
        EXPECT_NE(o.error, "") << args[0];
        EXPECT_EQ(o.error.find('\n'), std::string::npos);
    }
    EXPECT_NE(parse({"--bogus"}).error.find("--bogus"), std::string::npos);
    EXPECT_NE(parse({}, {{"PROBE_PORT", "x"}}).error.find("PROBE_PORT"), std::string::npos);
}

TEST(Options, HelpListsEveryOptionAndItsVariable) {
    EXPECT_TRUE(parse({"--help"}).help);
    const std::string text = usage();
    for (const char* name : {"--host", "--port", "--cache-dir", "--web-root", "--max-upload-mb",
                             "--max-pixels", "--threads", "--compute-threads", "--queue",
                             "--cache-mb", "--disk-cache-mb", "--read-timeout", "--write-timeout",
                             "--drain-timeout-s", "PROBE_DRAIN_TIMEOUT_S",
                             "--help", "PROBE_PORT", "PORT"})
        EXPECT_NE(text.find(name), std::string::npos) << name;
}

TEST(Options, DrainTimeoutFromEnvironmentAndCommandLine) {
    EXPECT_EQ(parse({}).options.drainTimeoutS, 30u);
    EXPECT_EQ(parse({}, {{"PROBE_DRAIN_TIMEOUT_S", "5"}}).options.drainTimeoutS, 5u);
    EXPECT_EQ(parse({"--drain-timeout-s", "0"}, {{"PROBE_DRAIN_TIMEOUT_S", "5"}})
                  .options.drainTimeoutS,
              0u);
    EXPECT_NE(parse({"--drain-timeout-s", "-1"}).error, "");
    EXPECT_NE(parse({"--drain-timeout-s", "3601"}).error, "");
}

TEST(Options, DependabilityOptionsFromEnvironmentAndCommandLine) {
    auto d = parse({});
    ASSERT_EQ(d.error, "");
    EXPECT_EQ(d.options.apiToken, "");
    EXPECT_EQ(d.options.corsOrigins, "*");
    EXPECT_EQ(d.options.pixelBudgetMb, 0u);
    EXPECT_EQ(d.options.deadlineS, 0u);
    auto o = parse({"--deadline-s", "7"}, {{"PROBE_API_TOKEN", "tok"},
                                           {"PROBE_CORS_ORIGINS", "https://a.example"},
                                           {"PROBE_PIXEL_BUDGET_MB", "512"},
                                           {"PROBE_DEADLINE_S", "3"},
                                           {"PROBE_DEBUG_DISK_WRITE_DELAY_MS", "5"}});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.apiToken, "tok");
    EXPECT_EQ(o.options.corsOrigins, "https://a.example");
    EXPECT_EQ(o.options.pixelBudgetMb, 512u);
    EXPECT_EQ(o.options.deadlineS, 7u);
    EXPECT_EQ(o.options.debugDiskWriteDelayMs, 5u);
    EXPECT_NE(parse({"--deadline-s", "-1"}).error, "");
    EXPECT_NE(parse({"--api-token", ""}).error, "");
    for (const char* name : {"--api-token", "--cors-origins", "--pixel-budget-mb", "--deadline-s",
                             "--debug-disk-write-delay-ms"})
        EXPECT_NE(usage().find(name), std::string::npos) << name;
}

TEST(Options, ConnectionCapsBodyBudgetAndProxy) {
    auto d = parse({});
    ASSERT_EQ(d.error, "");
    EXPECT_EQ(d.options.maxConnections, 0u);  // from the descriptor limit
    EXPECT_EQ(d.options.maxConnectionsPerIp, 64u);
    EXPECT_EQ(d.options.bodyBudgetMb, 512u);
    EXPECT_FALSE(d.options.trustProxy);
    auto o = parse({"--max-connections", "100", "--trust-proxy", "on"},
                   {{"PROBE_MAX_CONNECTIONS_PER_IP", "8"}, {"PROBE_BODY_BUDGET_MB", "64"}});
    ASSERT_EQ(o.error, "");
    EXPECT_EQ(o.options.maxConnections, 100u);
    EXPECT_EQ(o.options.maxConnectionsPerIp, 8u);
    EXPECT_EQ(o.options.bodyBudgetMb, 64u);
    EXPECT_TRUE(o.options.trustProxy);
    EXPECT_NE(parse({"--trust-proxy", "yes"}).error, "");
    EXPECT_NE(parse({"--max-connections", "0"}).error, "");
    EXPECT_NE(parse({"--max-connections-per-ip", "-3"}).error, "");
    for (const char* name : {"--max-connections", "--max-connections-per-ip", "--trust-proxy",
                             "--body-budget-mb", "PROBE_TRUST_PROXY"})
        EXPECT_NE(usage().find(name), std::string::npos) << name;
}

TEST(Options, RendererIsEglOnDemandOrNone) {
    EXPECT_EQ(parse({}).options.renderer, "egl");
    for (const char* v : {"egl", "on-demand", "none"}) {
        EXPECT_EQ(parse({"--renderer", v}).options.renderer, v);
        EXPECT_EQ(parse({}, {{"PROBE_RENDERER", v}}).options.renderer, v);
    }
    const std::string error = parse({"--renderer", "lazy"}).error;
    EXPECT_NE(error.find("expects egl, on-demand or none, got 'lazy'"), std::string::npos) << error;
}
