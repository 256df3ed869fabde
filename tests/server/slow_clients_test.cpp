// Slow and greedy clients against the REAL probe-server (loopback, free ports):
//   - a thousand connections that trickle (headers a byte at a time; bodies that declare
//     256 MB and send a byte now and then), from 20 loopback addresses, while /healthz and
//     uploads go on: /healthz p99 under 50 ms, uploads answered, every trickler cut off within
//     its timeout (short timeouts by options keep this to a few seconds);
//   - the connection caps (per address, in all, and per X-Forwarded-For behind --trust-proxy):
//     503 with Retry-After past them, counted in /metrics;
//   - the body budget: a body that does not fit answers 503 with Retry-After at once;
//   - a client that reads a 2048-px preview slowly holds no worker (--threads 1), gets every
//     byte when it does read, and one that stops reading is closed after --write-timeout.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "server_process.h"

namespace fs = std::filesystem;
using nlohmann::json;
using probe::test::connectTo;
using probe::test::makeHdr;
using probe::test::makeTempDir;
using probe::test::metric;
using probe::test::sendAll;
using probe::test::ServerProcess;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

class SlowClients : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = makeTempDir("probe-slow"); }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

// Raises this process's descriptor limit (the server, forked from it, inherits it).
bool raiseDescriptors(rlim_t want) {
    rlimit l{};
    if (::getrlimit(RLIMIT_NOFILE, &l) != 0) return false;
    if (l.rlim_cur >= want) return true;
    l.rlim_cur = std::min(want, l.rlim_max);
    return ::setrlimit(RLIMIT_NOFILE, &l) == 0 && l.rlim_cur >= want;
}

// A TCP connection to 127.0.0.1:port from the loopback address `from` (e.g. 127.0.1.3).
int connectFrom(const char* from, int port) {
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in local{};
    local.sin_family = AF_INET;
    inet_pton(AF_INET, from, &local.sin_addr);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
        ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

// Everything the server sends on `fd` until it closes or `limit` passes.
std::string readAll(int fd, std::chrono::milliseconds limit = 10s) {
    std::string out;
    const auto end = Clock::now() + limit;
    char buf[16384];
    while (Clock::now() < end) {
        pollfd p{fd, POLLIN, 0};
        const int ms =
            int(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count());
        if (::poll(&p, 1, std::max(ms, 1)) <= 0) break;
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        out.append(buf, std::size_t(n));
    }
    return out;
}

// `count` whole responses (status line, headers, a Content-Length body) read from `fd`, or
// fewer when it closes or `limit` passes.
std::vector<std::string> readResponses(int fd, int count, std::chrono::milliseconds limit = 10s) {
    std::vector<std::string> out;
    std::string data;
    const auto end = Clock::now() + limit;
    char buf[65536];
    while (int(out.size()) < count && Clock::now() < end) {
        const std::size_t head = data.find("\r\n\r\n");
        if (head != std::string::npos) {
            std::size_t length = 0;
            const std::size_t at = data.find("Content-Length: ");
            if (at != std::string::npos && at < head) length = std::stoul(data.substr(at + 16));
            if (data.size() >= head + 4 + length) {
                out.push_back(data.substr(0, head + 4 + length));
                data.erase(0, head + 4 + length);
                continue;
            }
        }
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        data.append(buf, std::size_t(n));
    }
    return out;
}

std::string readResponse(int fd) {
    const auto all = readResponses(fd, 1);
    return all.empty() ? std::string() : all[0];
}

// One GET /healthz on a fresh connection: the seconds from connect to the whole answer.
double healthzSeconds(int port) {
    const auto start = Clock::now();
    const int fd = connectTo(port);
    if (fd < 0) return 1e9;
    sendAll(fd, "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    const std::string answer = readAll(fd, 5s);
    ::close(fd);
    if (answer.rfind("HTTP/1.1 200", 0) != 0) return 1e9;
    return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string status(const std::string& answer) {
    return answer.substr(0, std::min<std::size_t>(12, answer.size()));
}

httplib::Result postHdr(const ServerProcess& s, const std::string& bytes) {
    return s.client()->Post("/v1/probes", bytes, "application/octet-stream");
}

long rssKb(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    return -1;
}

struct Trickler {
    int fd = -1;
    bool body = false;  // sends a body (else its headers) a byte at a time
    Clock::time_point started{};
    Clock::time_point closed{};
    std::string answer;
};

TEST_F(SlowClients, AThousandTricklersDoNotTakeTheServiceDown) {
    constexpr int kTricklers = 1000;
    if (!raiseDescriptors(2 * kTricklers + 256))
        GTEST_SKIP() << "cannot raise the descriptor limit to " << 2 * kTricklers + 256;
    ServerProcess s(dir_ / "cache",
                    {"--renderer", "none", "--header-timeout-s", "2", "--min-upload-rate-kb", "16",
                     "--read-timeout", "30", "--access-log", "off"});
    ASSERT_TRUE(s.started()) << s.log();

    // 20 addresses x 50 connections: under the default per-address cap of 64.
    std::vector<Trickler> tricklers(kTricklers);
    const std::string bodyHead =
        "POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: "
        "application/octet-stream\r\nContent-Length: 268435455\r\n\r\n";
    for (int i = 0; i < kTricklers; ++i) {
        Trickler& t = tricklers[std::size_t(i)];
        const std::string from = "127.0.1." + std::to_string(1 + i % 20);
        t.fd = connectFrom(from.c_str(), s.port());
        ASSERT_GE(t.fd, 0) << "connection " << i << ": " << std::strerror(errno);
        ::fcntl(t.fd, F_SETFL, O_NONBLOCK);
        t.body = i % 2 == 1;
        t.started = Clock::now();
        ASSERT_TRUE(
            sendAll(t.fd, t.body ? bodyHead : "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: "));
    }
    // A byte every 250 ms on each, and what comes back read, until the server closes each.
    std::atomic<bool> stop{false};
    std::thread trickle([&] {
        while (!stop) {
            std::size_t open = 0;
            for (Trickler& t : tricklers) {
                if (t.closed != Clock::time_point{}) continue;
                ++open;
                char buf[4096];
                ssize_t n;
                while ((n = ::recv(t.fd, buf, sizeof buf, MSG_DONTWAIT)) > 0)
                    t.answer.append(buf, std::size_t(n));
                if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {
                    t.closed = Clock::now();
                    continue;
                }
                ::send(t.fd, "z", 1, MSG_NOSIGNAL | MSG_DONTWAIT);
            }
            if (open == 0) return;
            std::this_thread::sleep_for(250ms);
        }
    });

    // While they trickle: /healthz on fresh connections, and real uploads.
    std::this_thread::sleep_for(200ms);
    const double connected = metric(s, "probe_http_connections");
    const long rss = rssKb(s.pid());
    std::vector<double> seconds;
    int uploads = 0;
    const auto attackEnd = Clock::now() + 1500ms;  // before the first cut-offs at 2 s
    while (Clock::now() < attackEnd) {
        seconds.push_back(healthzSeconds(s.port()));
        if (seconds.size() % 40 == 0) {
            // A size of its own for each upload: RGBE rounds makeHdr's seed-dependent colours,
            // so two seeds may give the same bytes (and a 200 for a known probe).
            auto r = postHdr(s, makeHdr(2 * (16 + uploads), 16 + uploads, 1000 + uploads));
            EXPECT_TRUE(r && r->status == 201) << (r ? r->body : "no answer");
            ++uploads;
        }
    }
    std::sort(seconds.begin(), seconds.end());
    const double p50 = seconds[seconds.size() / 2];
    const double p99 = seconds[std::min(seconds.size() - 1, seconds.size() * 99 / 100)];
    std::printf(
        "slow clients: %d tricklers, %.0f connections held, /healthz p50 %.1f ms p99 "
        "%.1f ms over %zu requests, %d uploads, server RSS %ld KiB\n",
        kTricklers, connected, p50 * 1e3, p99 * 1e3, seconds.size(), uploads, rss);
    EXPECT_GE(connected, kTricklers);
    EXPECT_LT(p99, 0.050);
    EXPECT_GE(uploads, 1);

    // Every trickler is cut off within its timeout: 2 s for the headers, the 2 s grace for a
    // body (a byte every 250 ms earns nothing at 16 KiB/s), plus the sweep and our polling.
    const auto deadline = Clock::now() + 6s;
    while (Clock::now() < deadline &&
           std::any_of(tricklers.begin(), tricklers.end(),
                       [](const Trickler& t) { return t.closed == Clock::time_point{}; }))
        std::this_thread::sleep_for(100ms);
    stop = true;
    trickle.join();
    int late = 0, with408 = 0;
    double slowest = 0;
    for (const Trickler& t : tricklers) {
        ::close(t.fd);
        ASSERT_NE(t.closed, Clock::time_point{}) << "a trickler was never cut off";
        const double after = std::chrono::duration<double>(t.closed - t.started).count();
        slowest = std::max(slowest, after);
        late += after > 3.0;
        with408 += t.answer.rfind("HTTP/1.1 408", 0) == 0;
    }
    std::printf("slow clients: all cut off, the last after %.2f s; %d answered 408\n", slowest,
                with408);
    EXPECT_EQ(late, 0) << "tricklers cut off later than 3 s after they began";
    EXPECT_GE(with408, kTricklers * 9 / 10);  // the rest were closed while writes would block
    EXPECT_GE(metric(s, "probe_http_refused_total{reason=\"timeout\"}"), kTricklers);
    EXPECT_EQ(metric(s, "probe_http_body_bytes"), 0);
    // A size no upload above had (they start at 32 x 16).
    auto after = postHdr(s, makeHdr(30, 15, 7));
    ASSERT_TRUE(after);
    EXPECT_EQ(after->status, 201);
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(SlowClients, ConnectionCapsAnswer503AndCount) {
    {  // Per address: the fifth from one address is refused; another address is not.
        ServerProcess s(dir_ / "a", {"--renderer", "none", "--max-connections-per-ip", "4"});
        ASSERT_TRUE(s.started()) << s.log();
        std::vector<int> held;
        for (int i = 0; i < 4; ++i) held.push_back(connectFrom("127.0.2.1", s.port()));
        std::this_thread::sleep_for(100ms);
        const int fifth = connectFrom("127.0.2.1", s.port());
        // X-Forwarded-For means nothing without --trust-proxy.
        sendAll(fifth, "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Forwarded-For: 192.0.2.1\r\n\r\n");
        const std::string refused = readResponse(fifth);
        EXPECT_EQ(status(refused), "HTTP/1.1 503") << refused;
        EXPECT_NE(refused.find("Retry-After: 1"), std::string::npos) << refused;
        EXPECT_NE(refused.find("too_many_connections"), std::string::npos) << refused;
        const int other = connectFrom("127.0.2.2", s.port());
        sendAll(other, "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
        EXPECT_EQ(status(readResponse(other)), "HTTP/1.1 200");
        EXPECT_EQ(metric(s, "probe_http_refused_total{reason=\"max_connections_per_ip\"}"), 1);
        ::close(fifth);
        ::close(other);
        ::close(held.back());  // one leaves: room for one more
        held.pop_back();
        std::this_thread::sleep_for(200ms);
        const int again = connectFrom("127.0.2.1", s.port());
        sendAll(again, "GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
        EXPECT_EQ(status(readResponse(again)), "HTTP/1.1 200");
        ::close(again);
        for (int fd : held) ::close(fd);
        EXPECT_EQ(s.stop(), 0);
    }
    {  // In all: of five connections, at most three are held; the others get 503 at once.
        ServerProcess s(dir_ / "b", {"--renderer", "none", "--max-connections", "3"});
        ASSERT_TRUE(s.started()) << s.log();
        std::vector<int> fds;
        for (int i = 0; i < 5; ++i) fds.push_back(connectTo(s.port()));
        int refused = 0;
        for (int fd : fds) {
            pollfd p{fd, POLLIN, 0};
            if (::poll(&p, 1, 300) <= 0) continue;  // held: the server waits for a request
            const std::string answer = readResponse(fd);
            EXPECT_EQ(status(answer), "HTTP/1.1 503") << answer;
            EXPECT_NE(answer.find("--max-connections"), std::string::npos) << answer;
            ++refused;
        }
        // At least two: a connection the server has not yet seen closing may still count.
        EXPECT_GE(refused, 2);
        EXPECT_LE(refused, 3);
        for (int fd : fds) ::close(fd);
        std::this_thread::sleep_for(200ms);
        EXPECT_EQ(metric(s, "probe_http_refused_total{reason=\"max_connections\"}"), refused);
        EXPECT_EQ(s.client()->Get("/healthz")->status, 200);  // room again
        EXPECT_EQ(s.stop(), 0);
    }
    {  // Behind a trusted proxy: per X-Forwarded-For client, all from the proxy's address.
        ServerProcess s(dir_ / "c", {"--renderer", "none", "--max-connections-per-ip", "2",
                                     "--trust-proxy", "on"});
        ASSERT_TRUE(s.started()) << s.log();
        auto request = [](const char* client) {
            return std::string("GET /healthz HTTP/1.1\r\nHost: x\r\nX-Forwarded-For: 10.9.9.9, ") +
                   client + "\r\n\r\n";
        };
        std::vector<int> held;
        for (int i = 0; i < 2; ++i) {
            held.push_back(connectTo(s.port()));
            sendAll(held.back(), request("198.51.100.7"));
        }
        std::this_thread::sleep_for(200ms);
        const int third = connectTo(s.port());
        sendAll(third, request("198.51.100.7"));
        const std::string refused = readResponse(third);
        EXPECT_NE(refused.find("HTTP/1.1 503"), std::string::npos) << refused;
        std::vector<int> others;
        for (int i = 0; i < 3; ++i) {  // more than 2 from the proxy's own address: fine
            others.push_back(connectTo(s.port()));
            sendAll(others.back(), request(i == 2 ? "198.51.100.8" : "198.51.100.9"));
            EXPECT_EQ(status(readResponse(others.back())), "HTTP/1.1 200");
        }
        EXPECT_EQ(metric(s, "probe_http_refused_total{reason=\"max_connections_per_ip\"}"), 1);
        ::close(third);
        for (int fd : held) ::close(fd);
        for (int fd : others) ::close(fd);
        EXPECT_EQ(s.stop(), 0);
    }
}

TEST_F(SlowClients, TheBodyBudgetAnswers503AtOnce) {
    ServerProcess s(dir_ / "cache",
                    {"--renderer", "none", "--body-budget-mb", "1", "--max-upload-mb", "8"});
    ASSERT_TRUE(s.started()) << s.log();
    // One body of 4 MiB, 2 MiB of it sent: alone, it may pass the 1 MiB budget.
    const int big = connectTo(s.port());
    ASSERT_TRUE(sendAll(big,
                        "POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: "
                        "application/octet-stream\r\nContent-Length: 4194304\r\n\r\n" +
                            std::string(2 << 20, 'x')));
    std::this_thread::sleep_for(300ms);
    EXPECT_GE(metric(s, "probe_http_body_bytes"), 2 << 20);
    // Another body now: 503 with Retry-After at once, not after a wait.
    const std::string hdr = makeHdr(32, 16, 3);
    const auto start = Clock::now();
    auto r = postHdr(s, hdr);
    const double waited = std::chrono::duration<double>(Clock::now() - start).count();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 503) << r->body;
    EXPECT_EQ(r->get_header_value("Retry-After"), "1");
    EXPECT_EQ(json::parse(r->body)["error"]["code"], "busy");
    EXPECT_LT(waited, 1.0);
    EXPECT_EQ(metric(s, "probe_http_refused_total{reason=\"body_budget\"}"), 1);
    // Requests without a body are not affected.
    EXPECT_EQ(s.client()->Get("/healthz")->status, 200);
    // The big one ends (an unusable image: 415); the budget is free again.
    ASSERT_TRUE(sendAll(big, std::string(2 << 20, 'x')));
    EXPECT_EQ(status(readResponse(big)), "HTTP/1.1 415");
    ::close(big);
    EXPECT_EQ(metric(s, "probe_http_body_bytes"), 0);
    auto ok = postHdr(s, hdr);
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok->status, 201);
    EXPECT_EQ(s.stop(), 0);
}

// A client that waits for "100 Continue" gets it from the transport before it sends the body,
// once, and then the answer; and a pipelined request behind the body is answered after it.
TEST_F(SlowClients, ExpectContinueAndPipelining) {
    ServerProcess s(dir_ / "cache", {"--renderer", "none"});
    ASSERT_TRUE(s.started()) << s.log();
    const std::string body = makeHdr(32, 16, 21);
    const int fd = connectTo(s.port());
    ASSERT_TRUE(sendAll(fd,
                        "POST /v1/probes HTTP/1.1\r\nHost: x\r\nExpect: 100-continue\r\n"
                        "Content-Type: application/octet-stream\r\nContent-Length: " +
                            std::to_string(body.size()) + "\r\n\r\n"));
    std::string got;
    char buf[4096];
    pollfd p{fd, POLLIN, 0};
    ASSERT_GT(::poll(&p, 1, 5000), 0) << "no 100 Continue";
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    ASSERT_GT(n, 0);
    EXPECT_EQ(std::string(buf, std::size_t(n)), "HTTP/1.1 100 Continue\r\n\r\n");
    ASSERT_TRUE(sendAll(fd, body + "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
    const std::vector<std::string> answers = readResponses(fd, 2);
    ::close(fd);
    ASSERT_EQ(answers.size(), 2u);
    EXPECT_EQ(status(answers[0]), "HTTP/1.1 201") << answers[0];
    EXPECT_EQ(status(answers[1]), "HTTP/1.1 200") << answers[1];
    EXPECT_EQ(answers[0].find("100 Continue"), std::string::npos);
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(SlowClients, ASlowReaderOfA2048PreviewHoldsNoWorker) {
    ServerProcess s(dir_ / "cache", {"--threads", "1", "--write-timeout", "2"});
    ASSERT_TRUE(s.started()) << s.log();
    if (const std::string renderer = probe::test::settledRenderer(s.port()); renderer != "ok")
        GTEST_SKIP() << "no EGL renderer here: " << renderer;
    // A noisy probe: its background makes a PNG of several MiB, more than socket buffers hold.
    std::string pfm = "PF\n128 64\n-1.0\n";
    std::uint32_t seed = 12345;
    for (int i = 0; i < 128 * 64 * 3; ++i) {
        seed = seed * 1664525u + 1013904223u;
        const float v = float(seed >> 8) / float(1 << 24);
        pfm.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    auto up = postHdr(s, pfm);
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201);
    const std::string id = json::parse(up->body)["id"];
    const std::string get =
        "GET /v1/probes/" + id +
        "/preview.png?size=2048&background=1&tonemap=aces HTTP/1.1\r\nHost: x\r\n\r\n";
    // Render it once, so that the slow reader below waits on the network only.
    auto png = s.client()->Get(
        ("/v1/probes/" + id + "/preview.png?size=2048&background=1&tonemap=aces").c_str());
    ASSERT_TRUE(png);
    ASSERT_EQ(png->status, 200);
    const std::size_t length = png->body.size();

    // Clients with a small receive window (4 KiB) that pipeline `count` requests for it: the
    // answers (several MiB) pass what the kernel buffers hold, so the server has bytes left
    // to send that the client does not take.
    auto slowClient = [&](int count) {
        int fd = ::socket(AF_INET, SOCK_STREAM, 0);
        int small = 4096;
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        addr.sin_port = htons(static_cast<std::uint16_t>(s.port()));
        EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
        std::string requests;
        for (int i = 0; i < count; ++i) requests += get;
        EXPECT_TRUE(sendAll(fd, requests));
        return fd;
    };
    // A reader that takes nothing for a second: meanwhile the one worker answers others.
    constexpr int kSlow = 10;
    const int slow = slowClient(kSlow);
    std::this_thread::sleep_for(500ms);
    EXPECT_GE(metric(s, "probe_http_sending_connections"), 1);
    for (int i = 0; i < 5; ++i) EXPECT_LT(healthzSeconds(s.port()), 0.5) << "the worker is held";
    std::this_thread::sleep_for(500ms);
    // Then it reads (the server sends as it does): every answer whole.
    const std::vector<std::string> answers = readResponses(slow, kSlow, 30s);
    ::close(slow);
    ASSERT_EQ(answers.size(), std::size_t(kSlow));
    for (const std::string& a : answers) {
        EXPECT_EQ(status(a), "HTTP/1.1 200");
        EXPECT_EQ(a.substr(a.find("\r\n\r\n") + 4), png->body);
    }

    // A reader that never reads is reset after --write-timeout (2 s), the rest unsent.
    constexpr int kStalled = 20;
    const int stalled = slowClient(kStalled);
    const auto start = Clock::now();
    std::this_thread::sleep_for(500ms);
    const double sending = metric(s, "probe_http_sending_connections");
    for (int i = 0; i < 3; ++i) EXPECT_LT(healthzSeconds(s.port()), 0.5) << "the worker is held";
    std::this_thread::sleep_for(3s);
    EXPECT_EQ(metric(s, "probe_http_sending_connections"), 0);
    const std::string partial = readAll(stalled, 5s);
    const double took = std::chrono::duration<double>(Clock::now() - start).count();
    ::close(stalled);
    EXPECT_GE(sending, 1);
    EXPECT_LT(partial.size(), kStalled * length);
    EXPECT_LT(took, 12.0);
    EXPECT_EQ(s.stop(), 0);
}

}  // namespace
