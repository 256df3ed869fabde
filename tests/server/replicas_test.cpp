// Scale-out with real processes on free loopback ports: a redis-server, RedisStore against it
// (round trip, TTL, corrupted values dropped, down and back), and two probe-server replicas
// with --cache redis://127.0.0.1:PORT behind Debian's nginx (generated nginx.conf, upstream of
// both). Through the balancer and directly: a result (and a preview) computed by one replica is
// served by the other from Redis without computing; with one replica killed nginx keeps answering; with Redis
// stopped the replicas compute locally and /healthz says degraded; with Redis back, sharing
// resumes. Skipped, with the reason, when redis-server or nginx is not installed
// (script/bootstrap installs both).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <hiredis.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "storage/disk_store.h"
#include "probe/document.h"
#include "storage/redis_store.h"
#include "server_process.h"

namespace fs = std::filesystem;
using nlohmann::json;
using probe::test::freePort;
using probe::test::healthz;
using probe::test::metric;
using probe::test::makeHdr;
using probe::test::makeTempDir;
using namespace std::chrono_literals;

namespace {

using Clock = std::chrono::steady_clock;

// An executable on PATH, or in the sbin folders a non-root PATH may lack (nginx lives there).
fs::path findProgram(const std::string& name) {
    std::vector<std::string> dirs;
    if (const char* path = std::getenv("PATH")) {
        std::stringstream s(path);
        for (std::string d; std::getline(s, d, ':');) dirs.push_back(d);
    }
    for (const char* d : {"/usr/sbin", "/usr/local/sbin", "/sbin", "/usr/bin"}) dirs.push_back(d);
    for (const auto& d : dirs) {
        fs::path p = fs::path(d) / name;
        if (!d.empty() && ::access(p.c_str(), X_OK) == 0) return p;
    }
    return {};
}

bool waitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(20ms);
    }
    return done();
}

// A child process with stdout and stderr in a log file; SIGTERM (then SIGKILL) when destroyed.
class Child {
public:
    Child(std::vector<std::string> args, const fs::path& log) : log_(log) {
        pid_ = ::fork();
        if (pid_ == 0) {
            int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
            if (fd >= 0) {
                ::dup2(fd, 1);
                ::dup2(fd, 2);
            }
            std::vector<char*> argv;
            for (auto& a : args) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(argv[0], argv.data());
            ::_exit(127);
        }
    }
    ~Child() { stop(); }
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;

    bool alive() {
        if (pid_ <= 0) return false;
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == 0) return true;
        pid_ = -1;
        return false;
    }
    void stop(int sig = SIGTERM) {
        if (pid_ <= 0) return;
        ::kill(pid_, sig);
        int status = 0;
        for (int i = 0; i < 400; ++i) {  // 10 s
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                return;
            }
            std::this_thread::sleep_for(25ms);
        }
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        pid_ = -1;
    }
    std::string log() const {
        std::ifstream in(log_);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }

private:
    pid_t pid_ = -1;
    fs::path log_;
};

struct RedisContextDeleter {
    void operator()(redisContext* c) const { redisFree(c); }
};
using RedisConn = std::unique_ptr<redisContext, RedisContextDeleter>;

RedisConn redisConnect(int port) {
    timeval tv{0, 300000};
    RedisConn c(redisConnectWithTimeout("127.0.0.1", port, tv));
    if (!c || c->err) return nullptr;
    redisSetTimeout(c.get(), tv);
    return c;
}

// One command (arguments as strings); the reply as text ("" for nil), "ERR" when it failed.
std::string redisRun(int port, std::vector<std::string> args) {
    RedisConn c = redisConnect(port);
    if (!c) return "ERR";
    std::vector<const char*> argv;
    std::vector<std::size_t> lens;
    for (const auto& a : args) {
        argv.push_back(a.data());
        lens.push_back(a.size());
    }
    auto* r = static_cast<redisReply*>(
        redisCommandArgv(c.get(), int(argv.size()), argv.data(), lens.data()));
    if (!r) return "ERR";
    std::string out;
    if (r->type == REDIS_REPLY_INTEGER) out = std::to_string(r->integer);
    else if (r->type == REDIS_REPLY_ERROR) out = "ERR " + std::string(r->str, r->len);
    else if (r->str) out.assign(r->str, r->len);
    freeReplyObject(r);
    return out;
}

// redis-server on `port`, no persistence, in `dir`.
class Redis {
public:
    Redis(const fs::path& dir, int port) : port_(port) {
        const fs::path bin = findProgram("redis-server");
        fs::create_directories(dir);
        child_ = std::make_unique<Child>(
            std::vector<std::string>{bin.string(), "--bind", "127.0.0.1", "--port",
                                     std::to_string(port), "--save", "", "--appendonly", "no",
                                     "--dir", dir.string(), "--daemonize", "no"},
            dir / "redis.log");
        ready_ = waitFor([&] { return redisRun(port_, {"PING"}) == "PONG"; }, 10s);
    }
    bool ready() const { return ready_; }
    int port() const { return port_; }
    void stop() { child_->stop(); }
    std::string log() const { return child_->log(); }

private:
    int port_;
    bool ready_ = false;
    std::unique_ptr<Child> child_;
};

std::unique_ptr<httplib::Client> client(int port) {
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port);
    c->set_connection_timeout(2, 0);
    c->set_read_timeout(30, 0);
    c->set_write_timeout(30, 0);
    return c;
}

double computed(int port) { return metric(port, "probe_computations_total{outcome=\"ok\"}"); }

// A probe-server replica on a free port sharing the Redis at `redisPort`.
class Replica {
public:
    Replica(const fs::path& dir, const std::string& name, int redisPort) : port_(freePort()) {
        child_ = std::make_unique<Child>(
            std::vector<std::string>{PROBE_SERVER_BIN, "--host", "127.0.0.1", "--port",
                                     std::to_string(port_), "--cache-dir",
                                     (dir / (name + "-cache")).string(), "--cache",
                                     "redis://127.0.0.1:" + std::to_string(redisPort),
                                     "--renderer", "egl", "--render-threads", "1",
                                     "--threads", "16"},
            dir / (name + ".log"));
        started_ = waitFor([&] { return child_->alive() && !healthz(port_).is_null(); }, 15s);
    }
    bool started() const { return started_; }
    int port() const { return port_; }
    bool alive() { return child_->alive(); }
    void kill9() { child_->stop(SIGKILL); }
    std::string log() const { return child_->log(); }

private:
    int port_;
    bool started_ = false;
    std::unique_ptr<Child> child_;
};

// nginx in the foreground with its own prefix folder: an upstream of `backends`.
class Nginx {
public:
    Nginx(const fs::path& dir, const std::vector<int>& backends) : port_(freePort()), dir_(dir) {
        fs::create_directories(dir);
        std::ostringstream conf;
        const std::string d = dir.string();
        if (::geteuid() == 0) conf << "user root;\n";  // workers must reach the temp folders
        conf << "worker_processes 1;\n"
             << "pid " << d << "/nginx.pid;\n"
             << "error_log " << d << "/error.log info;\n"
             << "events { worker_connections 256; }\n"
             << "http {\n"
             << "  access_log " << d << "/access.log;\n"
             << "  client_body_temp_path " << d << "/client_body;\n"
             << "  proxy_temp_path " << d << "/proxy;\n"
             << "  fastcgi_temp_path " << d << "/fastcgi;\n"
             << "  uwsgi_temp_path " << d << "/uwsgi;\n"
             << "  scgi_temp_path " << d << "/scgi;\n"
             << "  client_max_body_size 64m;\n"
             << "  upstream probe {\n";
        for (int p : backends)
            conf << "    server 127.0.0.1:" << p << " max_fails=1 fail_timeout=5s;\n";
        conf << "    keepalive 8;\n"
             << "  }\n"
             << "  server {\n"
             << "    listen 127.0.0.1:" << port_ << ";\n"
             << "    location / {\n"
             << "      proxy_pass http://probe;\n"
             << "      proxy_http_version 1.1;\n"
             << "      proxy_set_header Connection \"\";\n"
             // Uploads are idempotent (content-addressed): retried on the next replica too.
             << "      proxy_next_upstream error timeout non_idempotent;\n"
             << "      proxy_connect_timeout 1s;\n"
             << "      add_header X-Upstream $upstream_addr always;\n"
             << "    }\n"
             << "  }\n"
             << "}\n";
        std::ofstream(dir / "nginx.conf") << conf.str();
        child_ = std::make_unique<Child>(
            std::vector<std::string>{findProgram("nginx").string(), "-p", d, "-c",
                                     d + "/nginx.conf", "-e", d + "/error.log", "-g",
                                     "daemon off;"},
            dir / "nginx.out");
        started_ = waitFor([&] { return child_->alive() && !healthz(port_).is_null(); }, 10s);
    }
    bool started() const { return started_; }
    int port() const { return port_; }
    std::string log() const {
        std::ifstream in(dir_ / "error.log");
        return child_->log() +
               std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }

private:
    int port_;
    fs::path dir_;
    bool started_ = false;
    std::unique_ptr<Child> child_;
};

// The replica that answered through nginx: the last of $upstream_addr ("A, B" after a retry).
std::string servedBy(const httplib::Result& r) {
    std::string up = r->get_header_value("X-Upstream");
    if (auto comma = up.rfind(", "); comma != std::string::npos) up = up.substr(comma + 2);
    return up;
}


httplib::Result upload(int port, const std::string& bytes) {
    return client(port)->Post("/v1/probes", bytes, "application/octet-stream");
}

httplib::Result fetch(int port, const std::string& id) {
    return client(port)->Get(("/v1/probes/" + id).c_str());
}

class Live : public ::testing::Test {
protected:
    void SetUp() override {
        if (findProgram("redis-server").empty())
            GTEST_SKIP() << "redis-server is not installed (script/bootstrap installs it: "
                            "apt-get install redis-server)";
        dir_ = makeTempDir("probe-replicas");
    }
    void TearDown() override {
        if (!dir_.empty() && !HasFailure()) {
            std::error_code ec;
            fs::remove_all(dir_, ec);
        } else if (!dir_.empty()) {
            std::cerr << "logs kept in " << dir_ << "\n";
        }
    }
    fs::path dir_;
};

}  // namespace

TEST_F(Live, RedisStoreRoundTripTtlCorruptionAndRecovery) {
    const int port = freePort();
    auto redis = std::make_unique<Redis>(dir_ / "redis", port);
    ASSERT_TRUE(redis->ready()) << redis->log();

    probe::server::RedisConfig config;
    config.url = *probe::server::parseRedisUrl("redis://127.0.0.1:" + std::to_string(port));
    config.ttlSeconds = 120;
    config.backoffMin = 50ms;
    config.backoffMax = 200ms;
    probe::server::RedisStore store(config);
    EXPECT_TRUE(store.reachable());
    EXPECT_TRUE(store.writable());

    // Binary values with NULs, a megabyte and more.
    std::string big(3 << 20, '\0');
    for (std::size_t i = 0; i < big.size(); ++i) big[i] = char(i * 131 % 251);
    ASSERT_TRUE(store.put("result/abc?order=2", big));
    auto back = store.get("result/abc?order=2");
    ASSERT_TRUE(back);
    EXPECT_EQ(*back, big);
    EXPECT_FALSE(store.get("result/missing"));
    const long ttl = std::stol(redisRun(port, {"TTL", "probe:result/abc?order=2"}));
    EXPECT_GT(ttl, 100);
    EXPECT_LE(ttl, 120);

    // The record is the disk store's, checksummed: a flipped byte is dropped (and deleted).
    std::string record = redisRun(port, {"GET", "probe:result/abc?order=2"});
    EXPECT_EQ(record, probe::server::DiskStore::encode("result/abc?order=2", big));
    record[record.size() / 2] ^= 1;
    ASSERT_EQ(redisRun(port, {"SET", "probe:result/abc?order=2", record}), "OK");
    EXPECT_FALSE(store.get("result/abc?order=2"));
    EXPECT_EQ(store.stats().corrupt, 1u);
    EXPECT_EQ(redisRun(port, {"EXISTS", "probe:result/abc?order=2"}), "0");
    // A valid record of another key under this key: dropped too.
    ASSERT_EQ(redisRun(port, {"SET", "probe:k1", probe::server::DiskStore::encode("k2", "v")}),
              "OK");
    EXPECT_FALSE(store.get("k1"));
    EXPECT_EQ(store.stats().corrupt, 2u);
    ASSERT_EQ(redisRun(port, {"SET", "probe:k3", "garbage"}), "OK");
    EXPECT_FALSE(store.get("k3"));
    EXPECT_EQ(store.stats().corrupt, 3u);

    // Down: misses and failed puts, quickly, and unreachable.
    ASSERT_TRUE(store.put("k", "v"));
    redis->stop();
    const auto t0 = Clock::now();
    EXPECT_FALSE(store.get("k"));
    EXPECT_FALSE(store.put("k", "v2"));
    EXPECT_FALSE(store.reachable());
    EXPECT_FALSE(store.writable());
    EXPECT_LT(Clock::now() - t0, 2s);

    // Back (empty: no persistence): reconnects after the backoff.
    redis = std::make_unique<Redis>(dir_ / "redis", port);
    ASSERT_TRUE(redis->ready()) << redis->log();
    EXPECT_TRUE(waitFor([&] { return store.reachable(); }, 5s)) << store.lastError();
    EXPECT_FALSE(store.get("k"));
    EXPECT_TRUE(store.put("k", "v3"));
    EXPECT_EQ(store.get("k").value_or(""), "v3");
    EXPECT_GE(store.stats().errors, 1u);
}

// /metrics of a Redis replica labels the store tier tier="redis" (hits from Redis counted
// there) and prints no tier="disk" store series, nor a byte or entry count it does not know.
TEST_F(Live, RedisReplicaMetricsLabelTheRedisTier) {
    const int redisPort = freePort();
    Redis redis(dir_ / "redis", redisPort);
    ASSERT_TRUE(redis.ready()) << redis.log();
    Replica a(dir_, "a", redisPort), b(dir_, "b", redisPort);
    ASSERT_TRUE(a.started()) << a.log();
    ASSERT_TRUE(b.started()) << b.log();
    const std::string hdr = makeHdr(64, 32, 31);
    auto up = upload(a.port(), hdr);
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << up->body;
    auto got = fetch(b.port(), probe::sha256Hex(hdr));
    ASSERT_TRUE(got);
    ASSERT_EQ(got->status, 200) << got->body;
    EXPECT_EQ(got->get_header_value("X-Probe-Cache"), "redis");

    auto m = client(b.port())->Get("/metrics");
    ASSERT_TRUE(m);
    ASSERT_EQ(m->status, 200);
    EXPECT_GE(metric(b.port(), "probe_cache_hits_total{tier=\"redis\"}"), 1.0) << m->body;
    EXPECT_EQ(m->body.find("tier=\"disk\""), std::string::npos) << m->body;
    for (const char* omitted : {"probe_cache_bytes{tier=\"redis\"}",
                                "probe_cache_entries{tier=\"redis\"}",
                                "probe_cache_evictions_total{tier=\"redis\"}"})
        EXPECT_EQ(m->body.find(omitted), std::string::npos) << omitted << "\n" << m->body;
    EXPECT_NE(m->body.find("probe_cache_bytes{tier=\"memory\"}"), std::string::npos);
    EXPECT_EQ(metric(b.port(), "probe_cache_store_up{backend=\"redis\"}"), 1.0);
}

TEST_F(Live, ReplicasShareOneRedisBehindNginx) {
    if (findProgram("nginx").empty())
        GTEST_SKIP() << "nginx is not installed (script/bootstrap installs it: apt-get install "
                        "nginx)";
    const auto t0 = Clock::now();
    const int redisPort = freePort();
    auto redis = std::make_unique<Redis>(dir_ / "redis", redisPort);
    ASSERT_TRUE(redis->ready()) << redis->log();
    Replica a(dir_, "a", redisPort), b(dir_, "b", redisPort);
    ASSERT_TRUE(a.started()) << a.log();
    ASSERT_TRUE(b.started()) << b.log();
    Nginx lb(dir_ / "nginx", {a.port(), b.port()});
    ASSERT_TRUE(lb.started()) << lb.log();
    for (Replica* r : {&a, &b}) {
        json h = healthz(r->port());
        EXPECT_EQ(h["status"], "ok") << h.dump();
        EXPECT_EQ(h["cache"]["backend"], "redis") << h.dump();
        EXPECT_EQ(h["cache"]["reachable"], true) << h.dump();
        EXPECT_EQ(h["cache"]["last_error"], "") << h.dump();
    }

    // 1. Upload through the balancer: one replica computes, both answer from the shared cache.
    const std::string hdr1 = makeHdr(64, 32, 11);
    const std::string id1 = probe::sha256Hex(hdr1);
    auto up = upload(lb.port(), hdr1);
    ASSERT_TRUE(up);
    ASSERT_EQ(up->status, 201) << up->body;
    EXPECT_EQ(json::parse(up->body)["id"], id1);
    EXPECT_FALSE(up->get_header_value("X-Upstream").empty());
    EXPECT_EQ(computed(a.port()) + computed(b.port()), 1.0);
    const bool aComputed = computed(a.port()) == 1.0;
    Replica& computer = aComputed ? a : b;
    Replica& other = aComputed ? b : a;
    auto fromOther = fetch(other.port(), id1);
    ASSERT_TRUE(fromOther);
    EXPECT_EQ(fromOther->status, 200) << fromOther->body;
    EXPECT_EQ(fromOther->get_header_value("X-Probe-Cache"), "redis");
    EXPECT_EQ(json::parse(fromOther->body)["id"], id1);
    auto fromComputer = fetch(computer.port(), id1);
    ASSERT_TRUE(fromComputer);
    EXPECT_EQ(fromComputer->status, 200);
    EXPECT_EQ(fromComputer->get_header_value("X-Probe-Cache"), "memory");
    EXPECT_EQ(fromComputer->body, fromOther->body);
    EXPECT_EQ(computed(other.port()), 0.0) << "the other replica did not recompute";
    // The same upload through the other replica is known there (200, not 201).
    auto again = upload(other.port(), hdr1);
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 200) << again->body;
    EXPECT_EQ(computed(other.port()), 0.0);
    // Previews are shared too: rendered once, the same PNG from the other replica.
    const std::string preview = "/v1/probes/" + id1 + "/preview.png?size=32";
    auto png1 = client(computer.port())->Get(preview.c_str());
    ASSERT_TRUE(png1);
    ASSERT_EQ(png1->status, 200) << png1->body;
    EXPECT_EQ(png1->get_header_value("X-Probe-Cache"), "computed");
    auto png2 = client(other.port())->Get(preview.c_str());
    ASSERT_TRUE(png2);
    ASSERT_EQ(png2->status, 200) << png2->body;
    EXPECT_EQ(png2->get_header_value("X-Probe-Cache"), "redis");
    EXPECT_EQ(png2->body, png1->body);
    // Balanced GETs reach both replicas, and all answer.
    std::set<std::string> upstreams;
    for (int i = 0; i < 6; ++i) {
        auto r = fetch(lb.port(), id1);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 200);
        upstreams.insert(servedBy(r));
    }
    EXPECT_EQ(upstreams.size(), 2u);

    // 2. Redis stops: answers keep coming (memory, or computed locally); /healthz degraded.
    redis->stop();
    for (Replica* r : {&a, &b}) {
        auto got = fetch(r->port(), id1);
        ASSERT_TRUE(got);
        EXPECT_EQ(got->status, 200);
        EXPECT_EQ(got->get_header_value("X-Probe-Cache"), "memory");
    }
    const std::string hdr2 = makeHdr(64, 32, 12);
    const double before = computed(a.port()) + computed(b.port());
    for (int i = 0; i < 2; ++i) {  // through nginx: whichever replica, it answers
        auto local = upload(lb.port(), hdr2);
        ASSERT_TRUE(local);
        EXPECT_TRUE(local->status == 201 || local->status == 200) << local->body;
        EXPECT_EQ(json::parse(local->body)["id"], probe::sha256Hex(hdr2));
    }
    EXPECT_GE(computed(a.port()) + computed(b.port()), before + 1);
    for (Replica* r : {&a, &b}) {
        json h = healthz(r->port());
        EXPECT_EQ(h["status"], "degraded") << h.dump();
        EXPECT_EQ(h["cache"]["backend"], "redis");
        EXPECT_EQ(h["cache"]["reachable"], false) << h.dump();
        EXPECT_NE(h["cache"].value("last_error", ""), "") << h.dump();  // why, for the operator
        EXPECT_GE(metric(r->port(), "probe_cache_store_errors_total"), 1.0);
        EXPECT_EQ(metric(r->port(), "probe_cache_store_up{backend=\"redis\"}"), 0.0);
    }

    // 3. Redis is back (empty): both recover, and sharing resumes.
    redis = std::make_unique<Redis>(dir_ / "redis", redisPort);
    ASSERT_TRUE(redis->ready()) << redis->log();
    for (Replica* r : {&a, &b})
        EXPECT_TRUE(waitFor([&] { return healthz(r->port())["status"] == "ok"; }, 8s))
            << healthz(r->port()).dump();
    const std::string hdr3 = makeHdr(64, 32, 13);
    const std::string id3 = probe::sha256Hex(hdr3);
    const double otherBefore = computed(other.port());
    auto up3 = upload(computer.port(), hdr3);
    ASSERT_TRUE(up3);
    EXPECT_EQ(up3->status, 201) << up3->body;
    auto shared3 = fetch(other.port(), id3);
    ASSERT_TRUE(shared3);
    EXPECT_EQ(shared3->status, 200) << shared3->body;
    EXPECT_EQ(shared3->get_header_value("X-Probe-Cache"), "redis");
    EXPECT_EQ(computed(other.port()), otherBefore);
    EXPECT_EQ(metric(other.port(), "probe_cache_store_up{backend=\"redis\"}"), 1.0);

    // 4. One replica dies (SIGKILL): nginx keeps serving from the survivor.
    computer.kill9();
    for (int i = 0; i < 6; ++i) {
        auto r = fetch(lb.port(), i % 2 ? id1 : id3);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 200) << r->body;
        EXPECT_EQ(servedBy(r), "127.0.0.1:" + std::to_string(other.port()));
    }
    const std::string hdr4 = makeHdr(64, 32, 14);
    auto up4 = upload(lb.port(), hdr4);
    ASSERT_TRUE(up4);
    EXPECT_EQ(up4->status, 201) << up4->body;
    EXPECT_TRUE(other.alive()) << other.log();
    const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    std::cout << "replicas scenario: " << secs << " s\n";
    EXPECT_LT(secs, 30.0);
}
