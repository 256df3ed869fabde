// RFC 9112 framing (framing_cases.h) against the REAL probe-server over raw sockets, and the
// same table through the in-process path that fuzz-http drives (InProcessServer: the same
// receiver and routes, no socket): each case's status, Connection: close, and whether the
// request pipelined after it is served. Over the socket also: a refused connection ends with
// an orderly close at once (no reset, no wait for a timeout).
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <filesystem>
#include <string>

#include "framing_cases.h"
#include "raw_http.h"
#include "server.h"
#include "server_process.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using probe::test::FramingCase;
using probe::test::framingCases;
using probe::test::kPipelinedHealthz;
using probe::test::splitResponses;

namespace {

std::string printable(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '\r')
            out += "\\r";
        else if (c == '\n')
            out += "\\n";
        else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
            out += "\\x" + std::to_string(int(static_cast<unsigned char>(c)));
        else
            out += c;
    }
    return out;
}

// What a case's answer must be, whatever carried it.
void expectAnswered(const FramingCase& c, const std::string& bytes) {
    SCOPED_TRACE(std::string(c.name) + ": " + printable(c.request));
    const auto responses = splitResponses(bytes);
    ASSERT_FALSE(responses.empty()) << "no answer: " << printable(bytes);
    EXPECT_EQ(responses[0].status, c.status) << responses[0].head;
    if (c.closes) {
        EXPECT_TRUE(responses[0].connectionClose) << responses[0].head;
        EXPECT_EQ(responses.size(), 1u) << "served after it: " << printable(bytes);
    } else {
        EXPECT_FALSE(responses[0].connectionClose) << responses[0].head;
        ASSERT_EQ(responses.size(), 2u) << printable(bytes);
        EXPECT_EQ(responses[1].status, 200) << responses[1].head;
    }
}

class Framing : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = probe::test::makeTempDir("probe-framing"); }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST_F(Framing, EachCaseThroughTheRealServer) {
    probe::test::ServerProcess s(dir_ / "cache", {"--renderer", "none"});
    ASSERT_TRUE(s.started()) << s.log();
    double slowestRefusal = 0;
    int refusals = 0;
    for (const FramingCase& c : framingCases()) {
        const int fd = probe::test::connectTo(s.port());
        ASSERT_GE(fd, 0);
        ASSERT_TRUE(probe::test::sendAll(fd, c.request + kPipelinedHealthz)) << c.name;
        // A good case's connection stays open: the end of our input lets the server close it.
        if (!c.closes) ::shutdown(fd, SHUT_WR);
        const probe::test::RawReply reply = probe::test::readUntilClosed(fd, 5s);
        ::close(fd);
        expectAnswered(c, reply.bytes);
        EXPECT_TRUE(reply.closed) << c.name << ": the server did not close";
        // A refusal is read out, not reset (the client reads its answer), and closes at once.
        if (c.status != 200) {
            EXPECT_FALSE(reply.reset) << c.name;
            EXPECT_LT(reply.seconds, 2.0) << c.name;
            slowestRefusal = std::max(slowestRefusal, reply.seconds);
            ++refusals;
        }
    }
    EXPECT_TRUE(s.alive());
    std::cout << "[ framing ] " << framingCases().size() << " cases, " << refusals
              << " refused; the slowest refusal closed " << slowestRefusal * 1000
              << " ms after it was sent\n";
}

TEST_F(Framing, EachCaseThroughTheInProcessPath) {
    probe::server::ServerOptions o;  // as fuzz-http sets them
    o.cacheDir = (dir_ / "cache").string();
    o.diskCacheMb = 0;
    o.cacheMb = 4;
    o.renderer = "none";
    o.maxUploadMb = 1;
    o.maxPixels = 1 << 16;
    o.computeThreads = 1;
    o.accessLog = false;
    probe::server::InProcessServer server(o);
    for (const FramingCase& c : framingCases())
        expectAnswered(c, server.exchange(c.request + kPipelinedHealthz));
}

// An HTTP/0.9 request line ("GET /", no version) is refused as it ends, not after the
// 20 s header timeout.
TEST_F(Framing, AnHttp09RequestLineIsRefusedAtOnce) {
    probe::test::ServerProcess s(dir_ / "cache", {"--renderer", "none"});
    ASSERT_TRUE(s.started()) << s.log();
    const int fd = probe::test::connectTo(s.port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(probe::test::sendAll(fd, "GET /\r\n"));
    const probe::test::RawReply reply = probe::test::readUntilClosed(fd, 5s);
    ::close(fd);
    const auto responses = splitResponses(reply.bytes);
    ASSERT_EQ(responses.size(), 1u) << reply.bytes;
    EXPECT_EQ(responses[0].status, 400);
    EXPECT_TRUE(responses[0].connectionClose);
    EXPECT_TRUE(reply.closed);
    EXPECT_LT(reply.seconds, 1.0);
}

}  // namespace
