// --api-token and the access log against the REAL probe-server: the bearer scheme is read
// without case, and neither a token sent in the query string nor the Authorization header
// reaches the log.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "server_process.h"

namespace fs = std::filesystem;
using probe::test::ServerProcess;

namespace {

int upload(const ServerProcess& s, const std::string& bytes, const std::string& authorization) {
    httplib::Headers headers;
    if (!authorization.empty()) headers.emplace("Authorization", authorization);
    auto res = s.client()->Post("/v1/probes", headers, bytes, "application/octet-stream");
    return res ? res->status : -1;
}

TEST(AuthAndLog, TheBearerSchemeIsCaseInsensitiveAndSecretsStayOutOfTheLog) {
    const fs::path dir = probe::test::makeTempDir("probe-auth");
    {
        const std::string token = "tok-9f2c1d";
        ServerProcess s(dir / "cache", {"--renderer", "none", "--api-token", token});
        ASSERT_TRUE(s.started()) << s.log();
        const std::string a = probe::test::makeHdr(32, 16, 71), b = probe::test::makeHdr(32, 16, 72),
                          c = probe::test::makeHdr(32, 16, 73);
        EXPECT_EQ(upload(s, a, "bearer " + token), 201);
        EXPECT_EQ(upload(s, b, "BEARER " + token), 201);
        EXPECT_EQ(upload(s, c, "Bearer " + token), 201);
        EXPECT_EQ(upload(s, a, "Bearer" + token), 401);
        EXPECT_EQ(upload(s, a, "Basic " + token), 401);
        EXPECT_EQ(upload(s, a, "bearer wrong"), 401);
        EXPECT_EQ(upload(s, a, ""), 401);

        // A token in the query string is no way to authenticate here, and is not logged.
        httplib::Headers headers = {{"Authorization", "Bearer " + token}};
        auto res = s.client()->Get("/healthz?access_token=qs-secret-1&frame=paper&api_key=qs-secret-2",
                                   headers);
        ASSERT_TRUE(res);
        EXPECT_EQ(res->status, 200);
        // The line is written once the answer is: wait for it.
        std::string log = s.log();
        for (int i = 0; i < 200 && log.find("access_token=") == std::string::npos; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            log = s.log();
        }
        EXPECT_NE(log.find("access_token=REDACTED&frame=paper&api_key=REDACTED"), std::string::npos)
            << log;
        EXPECT_EQ(log.find("qs-secret-1"), std::string::npos);
        EXPECT_EQ(log.find("qs-secret-2"), std::string::npos);
        EXPECT_EQ(log.find(token), std::string::npos) << "the token (or Authorization) was logged";
        EXPECT_EQ(log.find("Authorization"), std::string::npos);
        EXPECT_EQ(s.stop(), 0);
    }
    fs::remove_all(dir);
}

}  // namespace
