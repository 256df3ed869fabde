// The per-address cap against the REAL probe-server: a client that holds exactly the cap
// (--max-connections-per-ip, 64 by default) of keep-alive connections and opens a new one
// each time the server closes one (after its 1000th request) is never refused: a connection
// counts until it is closed, and one that is closing as the client reconnects does not
// push the new one over the cap. And the waiting itself: a connection over the cap is held
// while one of its address is with a worker, then admitted (that one closed) or refused (it
// stayed open); one more than could be made room for is refused at once.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "raw_http.h"
#include "server_process.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using probe::test::connectTo;
using probe::test::sendAll;
using probe::test::ServerProcess;

namespace {

constexpr int kCap = 64;                   // the default --max-connections-per-ip
constexpr int kRequestsPerConnection = 1000;  // the server closes a connection after these
constexpr int kBurst = 100;                // pipelined requests per write

struct ClientTally {
    int connections = 0;
    int answered = 0;
    int refused = 0;       // 503
    int otherStatus = 0;
    int connectFailed = 0;
    int closedWithoutClose = 0;  // ended before the server said Connection: close
};

// One of the cap's connections, for `lifetimes` connection lifetimes in a row: each sends
// its requests in pipelined bursts up to the server's per-connection limit, reads the
// answers and, once the server closes, reconnects at once.
ClientTally runClient(int port, int lifetimes) {
    const std::string request = "OPTIONS /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    ClientTally t;
    for (int life = 0; life < lifetimes; ++life) {
        const int fd = connectTo(port);
        if (fd < 0) {
            ++t.connectFailed;
            continue;
        }
        ++t.connections;
        int sent = 0;
        bool ended = false;
        std::string pending;
        while (!ended) {
            const int burst = std::min(kBurst, kRequestsPerConnection - sent);
            if (burst > 0) {
                std::string out;
                for (int i = 0; i < burst; ++i) out += request;
                if (!sendAll(fd, out)) break;
                sent += burst;
            }
            // Read this burst's answers.
            int got = 0;
            char buf[65536];
            while (got < burst || burst == 0) {
                const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
                if (n <= 0) {
                    ended = true;
                    break;
                }
                pending.append(buf, std::size_t(n));
                const auto responses = probe::test::splitResponses(pending);
                std::size_t consumed = 0;
                for (const auto& r : responses) {
                    consumed += r.head.size() + 4 + r.body.size();
                    ++got;
                    if (r.status == 503) ++t.refused;
                    else if (r.status == 204) ++t.answered;
                    else ++t.otherStatus;
                    if (r.connectionClose || r.status == 503) ended = true;
                }
                pending.erase(0, consumed);
                if (ended) break;
            }
            if (!ended && sent >= kRequestsPerConnection) {
                ++t.closedWithoutClose;  // all sent and answered, yet no close: stop here
                break;
            }
        }
        ::close(fd);
    }
    return t;
}

TEST(ReconnectCap, AClientHoldingExactlyTheCapIsNeverRefused) {
    const fs::path dir = probe::test::makeTempDir("probe-reconnect");
    {
        ServerProcess s(dir / "cache", {"--renderer", "none", "--access-log", "off"});
        ASSERT_TRUE(s.started()) << s.log();
        constexpr int kLifetimes = 2;
        std::vector<ClientTally> tallies(kCap);
        std::vector<std::thread> clients;
        const auto start = std::chrono::steady_clock::now();
        for (int i = 0; i < kCap; ++i)
            clients.emplace_back([&, i] { tallies[i] = runClient(s.port(), kLifetimes); });
        for (auto& c : clients) c.join();
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        ClientTally all;
        for (const auto& t : tallies) {
            all.connections += t.connections;
            all.answered += t.answered;
            all.refused += t.refused;
            all.otherStatus += t.otherStatus;
            all.connectFailed += t.connectFailed;
            all.closedWithoutClose += t.closedWithoutClose;
        }
        EXPECT_EQ(all.refused, 0);
        EXPECT_EQ(all.otherStatus, 0);
        EXPECT_EQ(all.connectFailed, 0);
        EXPECT_EQ(all.closedWithoutClose, 0);
        EXPECT_EQ(all.connections, kCap * kLifetimes);
        EXPECT_EQ(all.answered, kCap * kLifetimes * kRequestsPerConnection);
        std::cout << "[ cap ] " << kCap << " connections x " << kLifetimes << " lifetimes: "
                  << all.answered << " answers, " << all.refused << " refused, in " << seconds
                  << " s\n";
        EXPECT_EQ(s.stop(), 0);
    }
    fs::remove_all(dir);
}

std::string upload(const std::string& hdr, const std::string& extra = "") {
    return "POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: application/octet-stream\r\n" +
           extra + "Content-Length: " + std::to_string(hdr.size()) + "\r\n\r\n" + hdr;
}

int firstStatus(const probe::test::RawReply& r) {
    const auto responses = probe::test::splitResponses(r.bytes);
    return responses.empty() ? 0 : responses[0].status;
}

// A connection over the cap waits while one of its address is with a worker: admitted when
// that one closes, refused (503) when it stays open; one more than could be made room for is
// refused at once.
TEST(ReconnectCap, AConnectionOverTheCapWaitsForOneThatMayClose) {
    const fs::path dir = probe::test::makeTempDir("probe-park");
    {
        ServerProcess s(dir / "cache", {"--renderer", "none", "--max-connections-per-ip", "2",
                                        "--debug-compute-delay-ms", "800"});
        ASSERT_TRUE(s.started()) << s.log();
        const std::string get = "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
        for (const bool closes : {true, false}) {
            SCOPED_TRACE(closes ? "the working connection closes" : "it stays open");
            const int idle = connectTo(s.port());
            const int working = connectTo(s.port());
            ASSERT_GE(idle, 0);
            ASSERT_GE(working, 0);
            ASSERT_TRUE(sendAll(working, upload(probe::test::makeHdr(32, 16, closes ? 81 : 82),
                                                closes ? "Connection: close\r\n" : "")));
            std::this_thread::sleep_for(200ms);  // computing
            const auto start = std::chrono::steady_clock::now();
            const int waiting = connectTo(s.port());
            ASSERT_GE(waiting, 0);
            ASSERT_TRUE(sendAll(waiting, get));
            std::this_thread::sleep_for(50ms);
            const int extra = connectTo(s.port());  // nothing could make room for this one
            ASSERT_GE(extra, 0);
            ASSERT_TRUE(sendAll(extra, get));
            const auto extraReply = probe::test::readUntilClosed(extra, 5s);
            EXPECT_EQ(firstStatus(extraReply), 503);
            EXPECT_LT(extraReply.seconds, 0.5);
            const auto waited = probe::test::readUntilClosed(waiting, 5s);
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            EXPECT_EQ(firstStatus(waited), closes ? 200 : 503) << waited.bytes;
            EXPECT_GT(seconds, 0.4);  // it waited for the computation
            EXPECT_LT(seconds, 3.0);
            const auto done = probe::test::readUntilClosed(working, closes ? 5s : 500ms);
            EXPECT_EQ(firstStatus(done), 201);
            for (int fd : {idle, working, waiting, extra}) ::close(fd);
            std::this_thread::sleep_for(100ms);
        }
        EXPECT_EQ(s.stop(), 0);
    }
    fs::remove_all(dir);
}

}  // namespace
