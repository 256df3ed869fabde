// What the access log writes of a query string (redactQuery) and how a bearer token is read
// from Authorization (bearerCredentials), without a server.
#include <gtest/gtest.h>

#include "http/access_log.h"
#include "http/bearer_auth.h"

using probe::server::bearerCredentials;
using probe::server::isSecretQueryKey;
using probe::server::redactQuery;

TEST(AccessLog, TokenLikeQueryValuesAreRedacted) {
    EXPECT_EQ(redactQuery("access_token=abc"), "access_token=REDACTED");
    EXPECT_EQ(redactQuery("frame=paper&token=abc&size=64"), "frame=paper&token=REDACTED&size=64");
    EXPECT_EQ(redactQuery("API_KEY=1&key=2&Secret=3&password=4&sig=5"),
              "API_KEY=REDACTED&key=REDACTED&Secret=REDACTED&password=REDACTED&sig=REDACTED");
    // Percent-encoded key names are read as a server reads them.
    EXPECT_EQ(redactQuery("access%5Ftoken=abc"), "access%5Ftoken=REDACTED");
    EXPECT_EQ(redactQuery("my_refresh_token=a&github_client_secret=b&aws_key=c"),
              "my_refresh_token=REDACTED&github_client_secret=REDACTED&aws_key=REDACTED");
    // Everything else is kept as sent, separators and empty parts included.
    EXPECT_EQ(redactQuery("frame=paper&size=64&&flag"), "frame=paper&size=64&&flag");
    EXPECT_EQ(redactQuery(""), "");
    EXPECT_EQ(redactQuery("tokens_used=3"), "tokens_used=3");
    EXPECT_EQ(redactQuery("keyframe=2&monkey=1"), "keyframe=2&monkey=1");
    EXPECT_EQ(redactQuery("token=a=b&x=1"), "token=REDACTED&x=1");
}

TEST(AccessLog, SecretKeysAreNamedCaseInsensitively) {
    for (const char* k : {"access_token", "ACCESS_TOKEN", "id_token", "apikey", "api-key",
                          "authorization", "session", "client_secret", "db_password"})
        EXPECT_TRUE(isSecretQueryKey(k)) << k;
    for (const char* k : {"frame", "size", "layout", "id", "tokens", "keys"})
        EXPECT_FALSE(isSecretQueryKey(k)) << k;
}

TEST(BearerAuth, TheSchemeIsCaseInsensitive) {
    EXPECT_EQ(bearerCredentials("Bearer abc").value_or(""), "abc");
    EXPECT_EQ(bearerCredentials("bearer abc").value_or(""), "abc");
    EXPECT_EQ(bearerCredentials("BEARER abc").value_or(""), "abc");
    EXPECT_EQ(bearerCredentials("bEaReR   abc").value_or(""), "abc");  // 1*SP
}

TEST(BearerAuth, OtherSchemesAndEmptyTokensAreNotBearer) {
    EXPECT_FALSE(bearerCredentials(""));
    EXPECT_FALSE(bearerCredentials("Bearer"));
    EXPECT_FALSE(bearerCredentials("Bearer "));
    EXPECT_FALSE(bearerCredentials("Bearerabc"));
    EXPECT_FALSE(bearerCredentials("Basic YWJjOmRlZg=="));
    EXPECT_FALSE(bearerCredentials("Bear abc"));
}
