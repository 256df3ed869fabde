// RequestReceiver on a fake clock and in-memory bytes: framing (Content-Length, chunked,
// pipelining; the RFC 9112 table itself runs in framing_test.cpp), the limits it applies while bytes arrive (413, 400, 431, 408), the body budget
// (503) and the buffer reserved once and reused.
#include "transport/request_receiver.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "probe/sha256.h"

namespace {

using namespace probe::server;
using namespace std::chrono_literals;
using Clock = RequestReceiver::Clock;
using State = RequestReceiver::State;

RequestLimits receiverLimits() {
    RequestLimits l;
    l.maxHeaderBytes = 4096;
    l.headerTimeout = 2s;
    l.bodyGrace = 2s;
    l.minBodyBytesPerSecond = 1000;
    l.betweenReads = 10s;
    l.maxBodyBytes = 1 << 20;
    return l;
}

struct Receiving {
    BodyBudget budget{0};
    BufferPool pool{64 * 1024, 16 << 20};
};

std::string post(std::size_t bodySize, const std::string& extra = "") {
    return "POST /v1/probes HTTP/1.1\r\nHost: x\r\n" + extra +
           "Content-Length: " + std::to_string(bodySize) + "\r\n\r\n" + std::string(bodySize, 'b');
}

TEST(RequestReceiver, ARequestInPiecesIsCompleteOnlyAtItsEnd) {
    Receiving f;
    RequestReceiver r(receiverLimits(), f.budget, f.pool);
    const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    const Clock::time_point t0{};
    EXPECT_EQ(r.state(), State::Waiting);
    EXPECT_EQ(r.feed(get.substr(0, 5), t0), 5u);
    EXPECT_EQ(r.state(), State::Headers);
    r.feed(get.substr(5, 20), t0 + 1ms);
    EXPECT_EQ(r.state(), State::Headers);
    r.feed(get.substr(25), t0 + 2ms);
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_EQ(r.request(), get);
    EXPECT_EQ(r.headerSize(), get.size());
    EXPECT_EQ(r.headersAt(), t0 + 2ms);
    EXPECT_TRUE(r.space().empty());  // nothing more is read until it is answered
}

TEST(RequestReceiver, AContentLengthBodyIsReadIntoOneBlockUpToItsEndOnly) {
    Receiving f;
    RequestReceiver r(receiverLimits(), f.budget, f.pool);
    const std::string req = post(100000);
    const std::size_t head = req.size() - 100000;
    r.feed(req.substr(0, head + 10), Clock::time_point{});
    ASSERT_EQ(r.state(), State::Body);
    // The whole rest is one read's room: reserved at the end of the headers, no growth after.
    EXPECT_EQ(r.space().size(), 100000u - 10);
    const char* block = r.space().data() - head - 10;
    const std::string next = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    EXPECT_EQ(r.feed(req.substr(head + 10) + next, Clock::time_point{}), req.size() - head - 10);
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_EQ(r.request().data(), block);
    EXPECT_EQ(r.request(), req);
    EXPECT_EQ(r.request().substr(r.headerSize()), std::string(100000, 'b'));
}

TEST(RequestReceiver, PipelinedRequestsComeOneAtATime) {
    Receiving f;
    RequestReceiver r(receiverLimits(), f.budget, f.pool);
    const std::string a = "GET /a HTTP/1.1\r\nHost: x\r\n\r\n", b = post(3), c = "GET /c HTTP/1.1\r\nHost: x\r\n\r\n";
    EXPECT_EQ(r.feed(a + b + c, Clock::time_point{}), (a + b + c).size());
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_EQ(r.request(), a);
    r.next(Clock::time_point{});
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_EQ(r.request(), b);
    r.next(Clock::time_point{});
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_EQ(r.request(), c);
    r.next(Clock::time_point{});
    EXPECT_EQ(r.state(), State::Waiting);
    EXPECT_FALSE(r.hasBytes());
}

TEST(RequestReceiver, ChunkedBodiesEndAtTheLastChunkAndItsTrailers) {
    Receiving f;
    RequestReceiver r(receiverLimits(), f.budget, f.pool);
    const std::string head = "POST /v1/probes HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
    const std::string body = "5\r\nhello\r\nA;ext=1\r\n0123456789\r\n0\r\nX-Trailer: t\r\n\r\n";
    const std::string next = "GET / HTTP/1.1\r\nHost: x\r\n\r\n";
    const std::string all = head + body + next;
    for (std::size_t i = 0; i < all.size() && r.state() != State::Complete; ++i)
        r.feed(all.substr(i, 1), Clock::time_point{});  // a byte at a time
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_TRUE(r.chunked());
    EXPECT_EQ(r.request(), head + body);
}

// The body's SHA-256, taken while it arrives, is the digest of its bytes (of a chunked body's
// data, not its framing), whatever the pieces it came in; none without a body.
TEST(RequestReceiver, TheBodysSha256IsTakenWhileItArrives) {
    Receiving f;
    const Clock::time_point t0{};
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        std::string body(300000, '\0');
        for (std::size_t i = 0; i < body.size(); ++i) body[i] = char((i * 7919) >> 3);
        const std::string req = "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 300000\r\n\r\n" + body;
        for (std::size_t at = 0; at < req.size(); at += 4093) r.feed(req.substr(at, 4093), t0);
        ASSERT_EQ(r.state(), State::Complete);
        EXPECT_EQ(r.bodySha256(), probe::sha256Hex(body));
        EXPECT_GE(r.bodyHashMs(), 0.0);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        const std::string all =
            "POST / HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
            "5\r\nhello\r\nA;ext=1\r\n0123456789\r\n0\r\nX-T: t\r\n\r\n";
        for (std::size_t i = 0; i < all.size(); ++i) r.feed(all.substr(i, 1), t0);
        ASSERT_EQ(r.state(), State::Complete);
        EXPECT_EQ(r.bodySha256(), probe::sha256Hex("hello0123456789"));
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // pipelined: each its own digest
        const std::string a = post(3), b = "GET /b HTTP/1.1\r\nHost: x\r\n\r\n", c = post(5);
        r.feed(a + b + c, t0);
        ASSERT_EQ(r.state(), State::Complete);
        EXPECT_EQ(r.bodySha256(), probe::sha256Hex("bbb"));
        r.next(t0);
        ASSERT_EQ(r.state(), State::Complete);
        EXPECT_EQ(r.bodySha256(), "") << "no body, no digest";
        r.next(t0);
        ASSERT_EQ(r.state(), State::Complete);
        EXPECT_EQ(r.bodySha256(), probe::sha256Hex("bbbbb"));
    }
}

TEST(RequestReceiver, AHeadLineIsRefusedAsItEnds) {
    Receiving f;
    const Clock::time_point t0{};
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // HTTP/0.9: no version
        r.feed("GET /\r\n", t0);
        EXPECT_EQ(r.state(), State::Refused);
        EXPECT_EQ(r.refusal(), ReadRefusal::Malformed);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // a field line without a colon
        r.feed("GET / HTTP/1.1\r\nNoColon\r\n", t0);
        EXPECT_EQ(r.state(), State::Refused);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // not yet: the line goes on
        r.feed("GET / HTTP/1.1\r\nNoColon", t0);
        EXPECT_EQ(r.state(), State::Headers);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        r.feed("GET / HTTP/3.0\r\n", t0);
        EXPECT_EQ(r.refusal(), ReadRefusal::VersionNotSupported);
    }
}

TEST(RequestReceiver, OneEmptyLineBeforeTheRequestLineIsSkippedAcrossReads) {
    Receiving f;
    const Clock::time_point t0{};
    RequestReceiver r(receiverLimits(), f.budget, f.pool);
    const std::string get = "GET /a HTTP/1.1\r\nHost: x\r\n\r\n";
    r.feed("\r", t0);  // a lone CR: wait for what follows
    EXPECT_EQ(r.state(), State::Headers);
    r.feed("\n" + get.substr(0, 3), t0);
    r.feed(get.substr(3), t0);
    ASSERT_EQ(r.state(), State::Complete);
    EXPECT_EQ(r.request(), get);  // without the empty line
    EXPECT_EQ(r.headerSize(), get.size());
}

TEST(RequestReceiver, ConnectionCloseAndHttp10EndTheConnection) {
    Receiving f;
    const Clock::time_point t0{};
    for (const auto& [head, last] : std::vector<std::pair<std::string, bool>>{
             {"GET / HTTP/1.1\r\nHost: x\r\n\r\n", false},
             {"GET / HTTP/1.1\r\nHost: x\r\nConnection: keep-alive, Close\r\n\r\n", true},
             {"GET / HTTP/1.0\r\n\r\n", true}}) {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        r.feed(head, t0);
        ASSERT_EQ(r.state(), State::Complete) << head;
        EXPECT_EQ(r.lastOfConnection(), last) << head;
    }
}

TEST(RequestReceiver, BodiesOverTheLimitAndBadFramingAreRefused) {
    Receiving f;
    const Clock::time_point t0{};
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // declared too large: refused at once
        r.feed("POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 1048577\r\n\r\n", t0);
        EXPECT_EQ(r.state(), State::Refused);
        EXPECT_EQ(r.refusal(), ReadRefusal::BodyTooLarge);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // chunks adding up past the limit
        r.feed("POST / HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n80000\r\n", t0);
        r.feed(std::string(0x80000, 'x') + "\r\n80001\r\n", t0);
        EXPECT_EQ(r.refusal(), ReadRefusal::BodyTooLarge);
    }
    for (const char* bad : {"Content-Length: 12x\r\n", "Content-Length: 1\r\nContent-Length: 2\r\n",
                            "Transfer-Encoding: gzip\r\n"}) {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        r.feed(std::string("POST / HTTP/1.1\r\nHost: x\r\n") + bad + "\r\n", t0);
        EXPECT_EQ(r.refusal(), ReadRefusal::Malformed) << bad;
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        r.feed("POST / HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n", t0);
        EXPECT_EQ(r.refusal(), ReadRefusal::Malformed);
    }
    {
        RequestLimits wide = receiverLimits();  // 414 and 431 from the limiter
        wide.maxHeaderBytes = 64 * 1024;
        RequestReceiver r(wide, f.budget, f.pool);
        r.feed("GET /" + std::string(9000, 'a'), t0);
        EXPECT_EQ(r.refusal(), ReadRefusal::RequestLineTooLong);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        std::string flood = "GET / HTTP/1.1\r\nHost: x\r\n";
        for (int i = 0; i < 2000; ++i) flood += "X-Flood: 0123456789abcdef\r\n";
        EXPECT_LT(r.feed(flood, t0), flood.size());  // stops taking bytes at the refusal
        EXPECT_EQ(r.refusal(), ReadRefusal::HeaderTooLarge);
    }
}

TEST(RequestReceiver, DeadlinesOnAFakeClock) {
    Receiving f;
    const Clock::time_point t0{};
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        r.feed("GET / HTTP/1.1\r\nHost: x\r\n", t0);
        EXPECT_FALSE(r.expire(t0 + 1999ms));
        EXPECT_TRUE(r.expire(t0 + 2001ms));
        EXPECT_EQ(r.refusal(), ReadRefusal::Timeout);
    }
    {
        // 256 MB declared, a byte a second: out after the grace, not after hours.
        RequestLimits l = receiverLimits();
        l.maxBodyBytes = std::uint64_t(1) << 30;
        RequestReceiver r(l, f.budget, f.pool);
        r.feed("POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 268435455\r\n\r\n", t0);
        ASSERT_EQ(r.state(), State::Body);
        Clock::time_point now = t0;
        for (int i = 0; i < 10 && !r.expire(now); ++i) {
            now += 1s;
            r.feed("b", now);
        }
        EXPECT_EQ(r.refusal(), ReadRefusal::Timeout);
        EXPECT_LE(now - t0, 3s);
    }
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);  // Waiting: the idle timeout is the loop's
        EXPECT_FALSE(r.expire(t0 + 3600s));
    }
}

TEST(RequestReceiver, TheBodyBudgetRefusesWhatDoesNotFitAndIsGivenBack) {
    BodyBudget budget(1000);
    BufferPool pool(64 * 1024, 16 << 20);
    const Clock::time_point t0{};
    RequestReceiver a(receiverLimits(), budget, pool), b(receiverLimits(), budget, pool), c(receiverLimits(), budget, pool);
    a.feed(post(800).substr(0, post(800).size() - 100), t0);  // 700 body bytes held
    ASSERT_EQ(a.state(), State::Body);
    EXPECT_EQ(budget.used(), 700u);
    b.feed(post(500).substr(0, 60), t0);  // its headers, then its body would pass the budget
    ASSERT_EQ(b.state(), State::Body);
    b.feed(std::string(400, 'b'), t0);
    EXPECT_EQ(b.refusal(), ReadRefusal::BodyBudget);
    EXPECT_EQ(budget.used(), 700u);  // b's bytes were given back at once
    a.feed(std::string(100, 'b'), t0);
    ASSERT_EQ(a.state(), State::Complete);
    EXPECT_EQ(budget.used(), 800u);  // held until answered
    RequestReceiver d(receiverLimits(), budget, pool);
    a.feed("", t0);
    a.next(t0);
    EXPECT_EQ(budget.used(), 0u);
    // A budget that is full refuses a new body at its headers.
    BodyBudget small(10);
    RequestReceiver e(receiverLimits(), small, pool), g(receiverLimits(), small, pool);
    e.feed(post(10).substr(0, post(10).size() - 1), t0);  // 9 body bytes
    e.feed("b", t0);
    ASSERT_EQ(e.state(), State::Complete);
    g.feed(post(5), t0);
    EXPECT_EQ(g.refusal(), ReadRefusal::BodyBudget);
    // One body alone may pass a budget below --max-upload-mb.
    BodyBudget tiny(10);
    RequestReceiver h(receiverLimits(), tiny, pool);
    h.feed(post(5000), t0);
    EXPECT_EQ(h.state(), State::Complete);
    (void)c;
    (void)d;
}

TEST(RequestReceiver, ContinueForwardedForAndReusedBlocks) {
    Receiving f;
    const Clock::time_point t0{};
    const std::string head =
        "POST / HTTP/1.1\r\nHost: x\r\nExpect: 100-continue\r\n"
        "X-Forwarded-For: 203.0.113.9, 198.51.100.4\r\nContent-Length: 200000\r\n\r\n";
    const char* block = nullptr;
    {
        RequestReceiver r(receiverLimits(), f.budget, f.pool);
        r.feed(head, t0);
        ASSERT_EQ(r.state(), State::Body);
        EXPECT_TRUE(r.wantsContinue());
        r.takeContinue();
        EXPECT_FALSE(r.wantsContinue());
        EXPECT_EQ(r.forwardedFor(), "198.51.100.4");  // the address our proxy appended
        r.feed(std::string(200000, 'b'), t0);
        ASSERT_EQ(r.state(), State::Complete);
        block = r.request().data();
        r.next(t0);
        EXPECT_GE(f.pool.pooledBytes(), head.size() + 200000);
    }
    // The next large body, on another connection, lands in the same block.
    RequestReceiver other(receiverLimits(), f.budget, f.pool);
    other.feed(head + std::string(200000, 'c'), t0);
    ASSERT_EQ(other.state(), State::Complete);
    EXPECT_EQ(other.request().data(), block);
    EXPECT_EQ(f.pool.pooledBytes(), 0u);
}

}  // namespace
