// RequestLimiter on a fake clock: header sizes and lines, the header deadline, the body's grace
// extended by the bytes received, and the limit between two reads.
#include <gtest/gtest.h>

#include <string>

#include "transport/request_limits.h"

namespace {

using namespace probe::server;
using namespace std::chrono_literals;
using Clock = RequestLimiter::Clock;

RequestLimits limiterLimits() {
    RequestLimits l;
    l.maxHeaderBytes = 1024;
    l.headerTimeout = 2s;
    l.bodyGrace = 2s;
    l.minBodyBytesPerSecond = 1000;
    l.betweenReads = 10s;
    return l;
}

TEST(RequestLimiter, HeadersMustArriveWithinTheHeaderTimeoutOfTheFirstByte) {
    RequestLimiter l(limiterLimits());
    const Clock::time_point t0{};
    l.beginRequest(t0);
    EXPECT_EQ(l.deadline(), t0 + 2s);
    // A byte now and then moves nothing: the header deadline is fixed.
    for (int i = 1; i <= 19; ++i) ASSERT_TRUE(l.headerBytes("x", 1, t0 + i * 100ms));
    EXPECT_EQ(l.deadline(), t0 + 2s);
    EXPECT_FALSE(l.expired(t0 + 2s));
    EXPECT_TRUE(l.expired(t0 + 2001ms));
    EXPECT_EQ(l.refusal(), ReadRefusal::Timeout);
}

TEST(RequestLimiter, TheBodyGraceGrowsOnlyWithTheBytesReceived) {
    RequestLimiter l(limiterLimits());
    const Clock::time_point t0{};
    l.beginRequest(t0);
    l.headersDone(t0 + 1s);
    EXPECT_EQ(l.deadline(), t0 + 3s);  // the grace, whatever length was declared
    l.bodyBytes(500, t0 + 2s);         // 500 bytes at 1000 B/s: half a second more
    EXPECT_EQ(l.deadline(), t0 + 3500ms);
    l.bodyBytes(1500, t0 + 3s);
    EXPECT_EQ(l.deadline(), t0 + 5s);
    EXPECT_FALSE(l.expired(t0 + 5s));
    EXPECT_TRUE(l.expired(t0 + 5001ms));
}

TEST(RequestLimiter, ATricklingBodyIsCutOffSoonAfterTheGrace) {
    // One byte a second against 1000 B/s earns a millisecond per second.
    RequestLimiter l(limiterLimits());
    const Clock::time_point t0{};
    l.beginRequest(t0);
    l.headersDone(t0);
    Clock::time_point now = t0;
    while (!l.expired(now)) {
        now += 1s;
        if (!l.expired(now)) l.bodyBytes(1, now);
    }
    EXPECT_LE(now - t0, 3s);
    EXPECT_EQ(l.refusal(), ReadRefusal::Timeout);
}

TEST(RequestLimiter, BetweenTwoReadsAtMostTheReadTimeout) {
    RequestLimits lim = limiterLimits();
    lim.bodyGrace = 3600s;
    lim.betweenReads = 1s;
    RequestLimiter l(lim);
    const Clock::time_point t0{};
    l.beginRequest(t0);
    l.headersDone(t0);
    l.bodyBytes(10, t0 + 900ms);
    EXPECT_EQ(l.deadline(), t0 + 1900ms);
    EXPECT_FALSE(l.expired(t0 + 1800ms));
    EXPECT_TRUE(l.expired(t0 + 1901ms));
}

TEST(RequestLimiter, LongLinesAndLargeHeaderBlocksAreRefused) {
    const Clock::time_point t0{};
    {
        RequestLimiter l(limiterLimits());
        l.beginRequest(t0);
        const std::string line(kMaxLineBytes + 1, 'a');
        EXPECT_FALSE(l.headerBytes(line.data(), line.size(), t0));
        EXPECT_EQ(l.refusal(), ReadRefusal::RequestLineTooLong);
    }
    {
        RequestLimits big = limiterLimits();
        big.maxHeaderBytes = 64 * 1024;
        RequestLimiter l(big);
        l.beginRequest(t0);
        ASSERT_TRUE(l.headerBytes("GET / HTTP/1.1\r\n", 16, t0));
        EXPECT_FALSE(l.inRequestLine());
        const std::string line(kMaxLineBytes + 1, 'h');
        EXPECT_FALSE(l.headerBytes(line.data(), line.size(), t0));
        EXPECT_EQ(l.refusal(), ReadRefusal::HeaderTooLarge);
    }
    {
        RequestLimiter l(limiterLimits());
        l.beginRequest(t0);
        std::string many;
        for (int i = 0; i < 40; ++i) many += "X-A: 0123456789012345678901234567890\r\n";
        EXPECT_FALSE(l.headerBytes(many.data(), many.size(), t0));
        EXPECT_EQ(l.refusal(), ReadRefusal::HeaderTooLarge);
    }
}

}  // namespace
