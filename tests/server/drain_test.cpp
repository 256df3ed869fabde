// SIGTERM against the REAL probe-server: the listener closes at once (new connections are
// refused), idle keep-alive connections close, a request being computed finishes (answered
// with Connection: close) and the process exits 0; past --drain-timeout-s what is left is
// answered 503 with Connection: close (a client still sending its body reads it, no reset)
// and the process exits 1; a second signal exits at once. --debug-compute-delay-ms makes the
// computations last.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <future>
#include <iostream>
#include <string>
#include <thread>

#include "raw_http.h"
#include "server_process.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using probe::test::connectTo;
using probe::test::RawReply;
using probe::test::readUntilClosed;
using probe::test::sendAll;
using probe::test::ServerProcess;
using probe::test::splitResponses;
using Clock = std::chrono::steady_clock;

namespace {

class Drain : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = probe::test::makeTempDir("probe-drain"); }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

std::string uploadRequest(const std::string& hdr) {
    return "POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: application/octet-stream\r\n"
           "Content-Length: " +
           std::to_string(hdr.size()) + "\r\n\r\n" + hdr;
}

// An upload sent whole on its own connection; its answer read until the server closes.
std::future<RawReply> uploadInFlight(int port, const std::string& hdr) {
    const int fd = connectTo(port);
    EXPECT_GE(fd, 0);
    EXPECT_TRUE(sendAll(fd, uploadRequest(hdr)));
    return std::async(std::launch::async, [fd] {
        RawReply r = readUntilClosed(fd, 20s);
        ::close(fd);
        return r;
    });
}

// Seconds until a connect to `port` is refused (polling every 10 ms), or 99.
double secondsUntilRefused(int port, std::chrono::milliseconds limit) {
    const auto start = Clock::now();
    while (Clock::now() - start < limit) {
        const int fd = connectTo(port);
        if (fd < 0) return std::chrono::duration<double>(Clock::now() - start).count();
        ::close(fd);
        std::this_thread::sleep_for(10ms);
    }
    return 99;
}

TEST_F(Drain, RequestsUnderWayFinishNewConnectionsAreRefusedAndTheExitIsClean) {
    ServerProcess s(dir_ / "cache", {"--renderer", "none", "--debug-compute-delay-ms", "1500",
                                     "--drain-timeout-s", "10"});
    ASSERT_TRUE(s.started()) << s.log();
    // An idle keep-alive connection (one answered request).
    const int idle = connectTo(s.port());
    ASSERT_TRUE(sendAll(idle, "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
    std::this_thread::sleep_for(200ms);
    auto upload = uploadInFlight(s.port(), probe::test::makeHdr(64, 32, 41));
    std::this_thread::sleep_for(300ms);  // received, computing

    const auto sigterm = Clock::now();
    s.signal(SIGTERM);
    const double refusedAfter = secondsUntilRefused(s.port(), 2s);
    EXPECT_LT(refusedAfter, 0.5) << "the listener stays open";
    std::cout << "[ drain ] new connections refused " << refusedAfter * 1000
              << " ms after SIGTERM\n";
    const RawReply idleEnd = readUntilClosed(idle, 2s);
    ::close(idle);
    EXPECT_TRUE(idleEnd.closed) << "an idle connection stays open through the drain";
    EXPECT_EQ(splitResponses(idleEnd.bytes).size(), 1u);  // its one answer, nothing more

    const RawReply answer = upload.get();
    const auto responses = splitResponses(answer.bytes);
    ASSERT_EQ(responses.size(), 1u) << answer.bytes;
    EXPECT_TRUE(responses[0].status == 201 || responses[0].status == 200) << responses[0].head;
    EXPECT_TRUE(responses[0].connectionClose) << responses[0].head;
    EXPECT_TRUE(answer.closed);
    EXPECT_EQ(s.waitExit(5s), 0) << s.log();
    const double drained = std::chrono::duration<double>(Clock::now() - sigterm).count();
    EXPECT_LT(drained, 5.0);
    std::cout << "[ drain ] clean drain: exit " << drained << " s after SIGTERM (compute 1.5 s)\n";
}

TEST_F(Drain, PastTheDrainTimeoutWhatIsLeftIsAnswered503) {
    ServerProcess s(dir_ / "cache", {"--renderer", "none", "--debug-compute-delay-ms", "8000",
                                     "--drain-timeout-s", "1"});
    ASSERT_TRUE(s.started()) << s.log();
    auto upload = uploadInFlight(s.port(), probe::test::makeHdr(64, 32, 42));
    // A client that sends a 100 kB body slowly, and keeps sending.
    const int slow = connectTo(s.port());
    ASSERT_TRUE(sendAll(slow, "POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: "
                              "application/octet-stream\r\nContent-Length: 100000\r\n\r\n0123"));
    std::atomic<bool> stopSending{false};
    std::thread trickle([&] {
        while (!stopSending) {
            if (::send(slow, "x", 1, MSG_NOSIGNAL) != 1) break;
            std::this_thread::sleep_for(50ms);
        }
    });
    std::this_thread::sleep_for(300ms);

    const auto sigterm = Clock::now();
    s.signal(SIGTERM);
    const RawReply slowEnd = readUntilClosed(slow, 5s);
    const double slowSeconds = std::chrono::duration<double>(Clock::now() - sigterm).count();
    stopSending = true;
    trickle.join();
    ::close(slow);
    const auto slowAnswers = splitResponses(slowEnd.bytes);
    ASSERT_EQ(slowAnswers.size(), 1u) << slowEnd.bytes;
    EXPECT_EQ(slowAnswers[0].status, 503);
    EXPECT_TRUE(slowAnswers[0].connectionClose);
    EXPECT_TRUE(slowEnd.closed);
    EXPECT_FALSE(slowEnd.reset);
    EXPECT_GT(slowSeconds, 0.8);  // it had the drain timeout to finish
    EXPECT_LT(slowSeconds, 3.0);

    const RawReply answer = upload.get();
    const double uploadSeconds = std::chrono::duration<double>(Clock::now() - sigterm).count();
    const auto responses = splitResponses(answer.bytes);
    ASSERT_EQ(responses.size(), 1u) << answer.bytes;
    EXPECT_EQ(responses[0].status, 503);
    EXPECT_TRUE(responses[0].connectionClose);
    EXPECT_LT(uploadSeconds, 3.0);  // not the 8 s computation
    EXPECT_EQ(s.waitExit(5s), 1) << s.log();
    std::cout << "[ drain ] timed-out drain (1 s): the slow body answered 503 after " << slowSeconds
              << " s, the computing upload by " << uploadSeconds << " s\n";
}

TEST_F(Drain, ASecondSignalExitsAtOnce) {
    ServerProcess s(dir_ / "cache", {"--renderer", "none", "--debug-compute-delay-ms", "8000",
                                     "--drain-timeout-s", "30"});
    ASSERT_TRUE(s.started()) << s.log();
    auto upload = uploadInFlight(s.port(), probe::test::makeHdr(64, 32, 43));
    std::this_thread::sleep_for(300ms);
    s.signal(SIGTERM);
    std::this_thread::sleep_for(300ms);
    EXPECT_TRUE(s.alive()) << "the first signal drains";
    s.signal(SIGINT);
    EXPECT_EQ(s.waitExit(1s), 128 + SIGINT) << s.log();
    upload.get();
}

}  // namespace
