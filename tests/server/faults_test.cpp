// probe-server under faults, with REAL processes (the binary on free loopback ports):
//   - kill -9 while a cache file is half written (--debug-disk-write-delay-ms pauses every
//     write halfway): after a restart on the same folder nothing damaged is served, temp files
//     are gone, every answer equals a fresh computation, and every probe whose POST had been
//     answered 201 is still there;
//   - a cache folder whose writes fail (its tmp/ replaced by a file: works as root, where chmod
//     does not stop writes): answers still come from compute, /healthz says "degraded" with
//     cache.writable false, and all is well again once the folder is writable;
//   - a file size limit (RLIMIT_FSIZE) that fails only big writes: "degraded" with
//     cache.last_write_error until a file as large fits again;
//   - clients that stall mid-body or vanish mid-upload: disconnected, nothing cached, the
//     server stays healthy;
//   - --api-token (401 JSON for uploads without the token, GETs open) and --cors-origins;
//   - oversized and flooding headers (414, 431, bounded reading) and trickling clients (408).
//
// "Acknowledged" here: the server answers 201 only after the disk store's put returned, which
// wrote a temp file, fsync'ed it, renamed it into objects/ and fsync'ed the folder. A kill -9
// cannot lose such a probe (tested below); power loss is what the fsyncs are for (not testable
// here). When the disk write fails (the degraded state) the upload is answered 200 without
// Location, `stored: false` and `X-Probe-Stored: false`: its document comes from memory only,
// /healthz says so, and such a probe does not survive a restart
// (tests/server/storage_truth_test.cpp goes through each write of the batch).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>
#include <thread>

#include "probe/document.h"
#include "server_process.h"
#include "storage/disk_store.h"

namespace fs = std::filesystem;
using nlohmann::json;
using probe::test::connectTo;
using probe::test::healthz;
using probe::test::makeHdr;
using probe::test::makeTempDir;
using probe::test::metric;
using probe::test::sendAll;
using probe::test::ServerProcess;
using namespace std::chrono_literals;

namespace {

httplib::Result post(const ServerProcess& s, const std::string& bytes,
                     const httplib::Headers& headers = {}) {
    return s.client()->Post("/v1/probes", headers, bytes, "application/octet-stream");
}

void expectJsonError(const httplib::Result& r, int status, const std::string& code) {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    json j = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(j.is_object() && j.contains("error")) << r->body;
    EXPECT_EQ(j["error"].value("code", ""), code) << r->body;
    EXPECT_FALSE(j["error"].value("message", "").empty());
}

// An upload answered without being stored: 200, no Location, said in the header and the body.
void expectUnstored(const httplib::Result& r) {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, 200) << r->body;
    EXPECT_FALSE(r->has_header("Location"));
    EXPECT_EQ(r->get_header_value("X-Probe-Stored"), "false");
    EXPECT_EQ(json::parse(r->body).value("stored", true), false) << r->body;
}

// The parts of a probe document that a computation decides (timings differ run to run).
json essence(const std::string& body) {
    json j = json::parse(body);
    return {{"id", j.at("id")},
            {"layout", j.at("layout")},
            {"width", j.at("width")},
            {"height", j.at("height")},
            {"order", j.at("order")},
            {"frame", j.at("frame")},
            {"coefficients", j.at("coefficients")},
            {"irradiance", j.at("irradiance")},
            {"matrices", j.at("matrices")}};
}

// Every object file in the store is a complete, checksummed entry for the key it names.
void expectStoreIntact(const fs::path& cache) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(cache / "objects", ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file()) continue;
        std::ifstream in(it->path(), std::ios::binary);
        std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        // Header: "probe-cache 2\n<sum> <key bytes> <payload bytes>\n<key><payload>".
        const auto l1 = file.find('\n'), l2 = file.find('\n', l1 + 1);
        ASSERT_NE(l2, std::string::npos) << it->path();
        const std::string line = file.substr(l1 + 1, l2 - l1 - 1);
        const auto s1 = line.find(' '), s2 = line.find(' ', s1 + 1);
        ASSERT_NE(s2, std::string::npos) << it->path();
        const std::size_t keySize = std::stoul(line.substr(s1 + 1, s2 - s1 - 1));
        const std::string key = file.substr(l2 + 1, keySize);
        EXPECT_TRUE(probe::server::DiskStore::decode(key, file)) << "damaged " << it->path();
        EXPECT_EQ(it->path().filename().string(), probe::sha256Hex(key));
    }
}

std::size_t tempFiles(const fs::path& cache) {
    std::size_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(cache / "tmp", ec))
        if (e.path().extension() == ".tmp") ++n;
    return n;
}

std::size_t objectFiles(const fs::path& cache) {
    std::size_t n = 0;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(cache / "objects", ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file()) ++n;
    return n;
}

// Waits (generously) until `pred` holds.
template <class F>
bool waitFor(F pred, std::chrono::milliseconds limit = 20s) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
        if (pred()) return true;
        std::this_thread::sleep_for(5ms);
    }
    return pred();
}

class Faults : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = makeTempDir("probe-faults-test"); }
    void TearDown() override {
        std::error_code ec;
        fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(dir_, ec);
    }
    // The document a fresh server on an empty folder computes for `bytes`.
    json fresh(const std::string& bytes) {
        ServerProcess ref(dir_ / ("ref" + std::to_string(++refs_)), {"--renderer", "none"});
        EXPECT_TRUE(ref.started()) << ref.log();
        auto r = post(ref, bytes);
        EXPECT_TRUE(r && r->status == 201);
        EXPECT_EQ(ref.stop(), 0);
        return r ? essence(r->body) : json();
    }
    fs::path dir_;
    int refs_ = 0;
};

}  // namespace

TEST_F(Faults, KillDuringEachCacheWriteServesNothingWrongAndLosesNothingAcknowledged) {
    const fs::path cache = dir_ / "cache";
    const std::string acked = makeHdr(64, 32, 1);
    const std::string ackedId = probe::sha256Hex(acked);
    const json ackedFresh = fresh(acked);

    // Acknowledged: a 201 means the entries are in objects/ already; a crash right after it
    // loses nothing.
    {
        ServerProcess s(cache, {"--renderer", "none", "--debug-disk-write-delay-ms", "100"});
        ASSERT_TRUE(s.started()) << s.log();
        auto r = post(s, acked);
        ASSERT_TRUE(r);
        ASSERT_EQ(r->status, 201) << r->body;
        s.kill9();
    }

    // The three writes of an upload: its bytes and its record (written ahead while the result
    // is computed) and its result bundle, then renamed together, the record last. Kill during
    // each; the probe was never acknowledged, and the result, paused halfway like the others,
    // was not complete either.
    const char* phases[] = {"result", "bytes", "probe"};
    int seed = 10;
    for (const char* phase : phases) {
        SCOPED_TRACE(phase);
        const std::string bytes = makeHdr(64, 32, ++seed);
        const std::string id = probe::sha256Hex(bytes);
        const std::string target =
            std::string(phase) == "result" ? "" : probe::sha256Hex(std::string(phase) + "/" + id);
        {
            ServerProcess s(cache, {"--renderer", "none", "--debug-disk-write-delay-ms", "1500"});
            ASSERT_TRUE(s.started()) << s.log();
            std::atomic<int> status{-1};
            std::thread client([&] {
                auto r = post(s, bytes);
                status = r ? r->status : 0;
            });
            // The temp file of the targeted write appears, half written (the write pauses).
            const bool midWrite = waitFor([&] {
                std::error_code ec;
                for (const auto& e : fs::directory_iterator(cache / "tmp", ec)) {
                    const std::string name = e.path().filename().string();
                    if (e.path().extension() == ".tmp" &&
                        (target.empty() || name.rfind(target, 0) == 0))
                        return true;
                }
                return false;
            });
            EXPECT_TRUE(midWrite) << s.log();
            s.kill9();
            client.join();
            EXPECT_EQ(status.load(), 0) << "no answer may come from a killed server";
            if (midWrite) {
                EXPECT_GE(tempFiles(cache), 1u) << "the kill left the partial write";
            }
        }
        expectStoreIntact(cache);  // a partial write never reaches objects/

        ServerProcess s(cache, {"--renderer", "none"});
        ASSERT_TRUE(s.started()) << s.log();
        EXPECT_EQ(tempFiles(cache), 0u) << "a restart removes the temp files of a crash";
        // The acknowledged probe is there and correct.
        auto a = s.client()->Get(("/v1/probes/" + ackedId).c_str());
        ASSERT_TRUE(a);
        ASSERT_EQ(a->status, 200) << a->body;
        EXPECT_EQ(essence(a->body), ackedFresh);
        // The interrupted one was never acknowledged: unknown, and an upload stores it anew,
        // correct (its result computed again: that write was interrupted too).
        auto g = s.client()->Get(("/v1/probes/" + id).c_str());
        ASSERT_TRUE(g);
        EXPECT_EQ(g->status, 404) << g->body;
        auto p = post(s, bytes);
        ASSERT_TRUE(p);
        EXPECT_EQ(p->status, 201) << p->body;
        EXPECT_EQ(essence(p->body), fresh(bytes));
        EXPECT_EQ(p->get_header_value("X-Probe-Cache"), "computed");
        EXPECT_EQ(metric(s, "probe_cache_corrupt_total"), 0);
        EXPECT_EQ(healthz(s).value("status", ""), "ok");
        EXPECT_EQ(s.stop(), 0);
    }
    expectStoreIntact(cache);
}

TEST_F(Faults, UnwritableCacheDegradesToComputeAndRecovers) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(cache, {"--renderer", "none"});
    ASSERT_TRUE(s.started()) << s.log();
    json h = healthz(s);
    EXPECT_EQ(h["status"], "ok");
    EXPECT_EQ(h["cache"]["writable"], true);

    // Writes fail: tmp/ (where every write starts) becomes a file. Unlike chmod a-w this also
    // stops a server running as root.
    fs::rename(cache / "tmp", cache / "tmp.away");
    std::ofstream(cache / "tmp") << "not a folder";
    h = healthz(s);
    EXPECT_EQ(h["status"], "degraded") << h.dump();
    EXPECT_EQ(h["cache"]["writable"], false) << h.dump();

    // Still answering, and correctly: from compute, then from memory.
    const std::string bytes = makeHdr(64, 32, 3);
    const std::string id = probe::sha256Hex(bytes);
    const std::size_t objectsBefore = objectFiles(cache);
    auto r = post(s, bytes);
    ASSERT_TRUE(r);
    expectUnstored(r);
    const json expected = fresh(bytes);
    EXPECT_EQ(essence(r->body), expected);
    auto g = s.client()->Get(("/v1/probes/" + id).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 200);
    EXPECT_EQ(essence(g->body), expected);
    EXPECT_GE(metric(s, "probe_cache_write_failures_total"), 1);
    EXPECT_EQ(objectFiles(cache), objectsBefore) << "nothing half-written reached objects/";

    // Writable again: healthy, and new results are durable again.
    fs::remove(cache / "tmp");
    fs::rename(cache / "tmp.away", cache / "tmp");
    h = healthz(s);
    EXPECT_EQ(h["status"], "ok") << h.dump();
    EXPECT_EQ(h["cache"]["writable"], true);
    const std::string later = makeHdr(64, 32, 4);
    auto r2 = post(s, later);
    ASSERT_TRUE(r2);
    EXPECT_EQ(r2->status, 201);
    EXPECT_EQ(r2->get_header_value("X-Probe-Stored"), "true");
    // The probe answered unstored is tried again by its next upload, now durably.
    auto again1 = post(s, bytes);
    ASSERT_TRUE(again1);
    EXPECT_EQ(again1->status, 201) << again1->body;
    EXPECT_EQ(again1->get_header_value("Location"), "/v1/probes/" + id);
    EXPECT_EQ(s.stop(), 0);

    ServerProcess again(cache, {"--renderer", "none"});
    ASSERT_TRUE(again.started()) << again.log();
    auto g2 = again.client()->Get(("/v1/probes/" + probe::sha256Hex(later)).c_str());
    ASSERT_TRUE(g2);
    EXPECT_EQ(g2->status, 200) << "written after recovery: on disk";
    EXPECT_EQ(g2->get_header_value("X-Probe-Cache"), "disk");
    // The probe answered unstored while degraded, stored by its upload after recovery.
    auto g3 = again.client()->Get(("/v1/probes/" + id).c_str());
    ASSERT_TRUE(g3);
    EXPECT_EQ(g3->status, 200);
    expectStoreIntact(cache);
    EXPECT_EQ(again.stop(), 0);
}

TEST_F(Faults, UnwritableByChmod) {
    // chmod a-w stops only an unprivileged writer: run as root, the test starts the server as
    // `nobody`, in folders of nobody's.
    const fs::path cache = dir_ / "cache";
    std::optional<uid_t> runAs;
    if (::geteuid() == 0) {
        const passwd* nobody = ::getpwnam("nobody");
        ASSERT_NE(nobody, nullptr) << "root, and no user nobody to run the server as";
        runAs = nobody->pw_uid;
        fs::create_directories(cache);
        ASSERT_EQ(::chown(dir_.c_str(), nobody->pw_uid, nobody->pw_gid), 0);
        ASSERT_EQ(::chown(cache.c_str(), nobody->pw_uid, nobody->pw_gid), 0);
    }
    ServerProcess s(cache, {"--renderer", "none"}, runAs);
    ASSERT_TRUE(s.started()) << s.log();
    fs::permissions(cache / "tmp",
                    fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                    fs::perm_options::remove);
    json h = healthz(s);
    EXPECT_EQ(h["status"], "degraded") << h.dump();
    auto r = post(s, makeHdr(32, 16, 5));
    ASSERT_TRUE(r);
    expectUnstored(r);
    fs::permissions(cache / "tmp", fs::perms::owner_all, fs::perm_options::add);
    EXPECT_EQ(healthz(s)["status"], "ok");
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(Faults, StalledAndVanishingUploadsAreDroppedAndNothingIsCached) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(cache, {"--renderer", "none", "--read-timeout", "1"});
    ASSERT_TRUE(s.started()) << s.log();
    const std::string bytes = makeHdr(64, 32, 6);
    const std::string head =
        "POST /v1/probes HTTP/1.1\r\nHost: x\r\n"
        "Content-Type: application/octet-stream\r\nContent-Length: " +
        std::to_string(bytes.size()) + "\r\n\r\n";

    // Stalls after half the body: the server closes the connection after the read timeout.
    int fd = connectTo(s.port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(sendAll(fd, head + bytes.substr(0, bytes.size() / 2)));
    timeval tv{20, 0};  // generous: the server must act long before this
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const auto start = std::chrono::steady_clock::now();
    char buf[4096];
    ssize_t n;
    std::string answer;
    while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) answer.append(buf, std::size_t(n));
    const int recvErrno = errno;
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ::close(fd);
    // Closed (or reset) by the server, not ended by our own 20 s receive timeout.
    EXPECT_TRUE(n == 0 || (recvErrno != EAGAIN && recvErrno != EWOULDBLOCK)) << recvErrno;
    EXPECT_LT(waited, 15.0);
    EXPECT_EQ(answer.find("201"), std::string::npos) << answer;

    // Vanishes mid-body: several clients close their sockets halfway.
    for (int i = 0; i < 4; ++i) {
        int c = connectTo(s.port());
        ASSERT_GE(c, 0);
        sendAll(c, head + bytes.substr(0, bytes.size() / 3));
        ::close(c);
    }
    // Still healthy; nothing of the unfinished uploads was cached.
    ASSERT_TRUE(waitFor([&] { return healthz(s).value("status", "") == "ok"; }));
    EXPECT_EQ(objectFiles(cache), 0u);
    auto g = s.client()->Get(("/v1/probes/" + probe::sha256Hex(bytes)).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 404);
    EXPECT_EQ(metric(s, "probe_computations_total{outcome=\"ok\"}"), 0);
    // And a whole upload still works.
    auto r = post(s, bytes);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 201);
    EXPECT_TRUE(s.alive());
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(Faults, ApiTokenGuardsUploadsOnly) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(cache, {"--renderer", "none", "--api-token", "s3cret-token"});
    ASSERT_TRUE(s.started()) << s.log();
    const std::string bytes = makeHdr(32, 16, 7);
    const std::string id = probe::sha256Hex(bytes);
    auto none = post(s, bytes);
    expectJsonError(none, 401, "unauthorized");
    EXPECT_EQ(none->get_header_value("WWW-Authenticate"), "Bearer");
    expectJsonError(post(s, bytes, {{"Authorization", "Bearer s3cret-tokeN"}}), 401,
                    "unauthorized");
    expectJsonError(post(s, bytes, {{"Authorization", "Bearer s3cret"}}), 401, "unauthorized");
    expectJsonError(post(s, bytes, {{"Authorization", "s3cret-token"}}), 401, "unauthorized");
    // Refused uploads stored nothing.
    auto g = s.client()->Get(("/v1/probes/" + id).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 404);
    auto ok = post(s, bytes, {{"Authorization", "Bearer s3cret-token"}});
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok->status, 201) << ok->body;
    // Reads stay open.
    g = s.client()->Get(("/v1/probes/" + id).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 200);
    EXPECT_EQ(healthz(s)["status"], "ok");
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(Faults, CorsAllowListEchoesOnlyListedOrigins) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(
        cache, {"--renderer", "none", "--cors-origins", "https://a.example, https://b.example"});
    ASSERT_TRUE(s.started()) << s.log();
    auto get = [&](const std::string& origin) {
        return s.client()->Get("/healthz", httplib::Headers{{"Origin", origin}});
    };
    auto a = get("https://a.example");
    ASSERT_TRUE(a);
    EXPECT_EQ(a->get_header_value("Access-Control-Allow-Origin"), "https://a.example");
    EXPECT_EQ(a->get_header_value("Vary"), "Origin");
    auto b = get("https://b.example");
    ASSERT_TRUE(b);
    EXPECT_EQ(b->get_header_value("Access-Control-Allow-Origin"), "https://b.example");
    auto evil = get("https://evil.example");
    ASSERT_TRUE(evil);
    EXPECT_EQ(evil->status, 200);
    EXPECT_FALSE(evil->has_header("Access-Control-Allow-Origin"));
    auto pre = s.client()->Options("/v1/probes",
                                   httplib::Headers{{"Origin", "https://b.example"},
                                                    {"Access-Control-Request-Method", "POST"}});
    ASSERT_TRUE(pre);
    EXPECT_EQ(pre->status, 204);
    EXPECT_EQ(pre->get_header_value("Access-Control-Allow-Origin"), "https://b.example");
    EXPECT_NE(pre->get_header_value("Access-Control-Allow-Headers").find("Authorization"),
              std::string::npos);
    EXPECT_EQ(s.stop(), 0);

    // The default stays '*'.
    ServerProcess open(dir_ / "cache2", {"--renderer", "none"});
    ASSERT_TRUE(open.started()) << open.log();
    auto any = open.client()->Get("/healthz", httplib::Headers{{"Origin", "https://evil.example"}});
    ASSERT_TRUE(any);
    EXPECT_EQ(any->get_header_value("Access-Control-Allow-Origin"), "*");
    EXPECT_EQ(open.stop(), 0);
}

TEST_F(Faults, DeadlineAnswers504AndCachesNothing) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(
        cache, {"--renderer", "none", "--deadline-s", "1", "--debug-compute-delay-ms", "2000"});
    ASSERT_TRUE(s.started()) << s.log();
    const std::string bytes = makeHdr(32, 16, 8);
    expectJsonError(post(s, bytes), 504, "deadline_exceeded");
    auto g = s.client()->Get(("/v1/probes/" + probe::sha256Hex(bytes)).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 404) << "a computation past its deadline stores nothing";
    expectJsonError(post(s, bytes), 504, "deadline_exceeded");  // computed again, not cached
    EXPECT_EQ(metric(s, "probe_deadline_exceeded_total"), 2);
    EXPECT_EQ(objectFiles(cache), 0u);
    EXPECT_EQ(healthz(s)["status"], "ok");
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(Faults, PixelBudgetBoundsDecodedPixelsInFlight) {
    const fs::path cache = dir_ / "cache";
    // 256x128 float RGB = 384 KiB each: two fit in 1 MiB, a third waits.
    ServerProcess s(cache, {"--renderer", "none", "--pixel-budget-mb", "1", "--compute-threads",
                            "4", "--debug-compute-delay-ms", "700"});
    ASSERT_TRUE(s.started()) << s.log();
    std::vector<std::string> images;
    for (int i = 0; i < 4; ++i) images.push_back(makeHdr(256, 128, 20 + i));
    std::vector<int> status(images.size(), -1);
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::thread> clients;
    for (std::size_t i = 0; i < images.size(); ++i)
        clients.emplace_back([&, i] {
            auto r = post(s, images[i]);
            status[i] = r ? r->status : 0;
        });
    for (auto& t : clients) t.join();
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (int st : status) EXPECT_EQ(st, 201);
    const json h = healthz(s);
    EXPECT_EQ(h["pixels"]["budget_bytes"], 1u << 20);
    EXPECT_LE(h["pixels"]["peak_bytes"].get<std::uint64_t>(), 1u << 20);
    EXPECT_GE(h["pixels"]["peak_bytes"].get<std::uint64_t>(), 256u * 128 * 12);
    EXPECT_EQ(h["pixels"]["bytes_in_use"], 0u);
    EXPECT_GE(took, 1.4) << "at most two of the four ran at once";  // a lower bound only
    EXPECT_EQ(s.stop(), 0);
}

TEST_F(Faults, OversizedHeadersAndTargetsGetJsonErrors) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(cache, {"--renderer", "none", "--max-header-kb", "16"});
    ASSERT_TRUE(s.started()) << s.log();
    const std::string big(9000, 'a');
    // One header line over 8 KiB, and many short ones over --max-header-kb: 431.
    expectJsonError(s.client()->Get("/healthz", httplib::Headers{{"X-Big", big}}), 431,
                    "request_header_fields_too_large");
    httplib::Headers many;
    for (int i = 0; i < 40; ++i) many.emplace("X-Many-" + std::to_string(i), std::string(500, 'b'));
    expectJsonError(s.client()->Get("/healthz", many), 431, "request_header_fields_too_large");
    // Just under the limit is fine.
    many.erase(many.find("X-Many-0"), many.end());
    for (int i = 0; i < 25; ++i) many.emplace("X-Ok-" + std::to_string(i), std::string(500, 'b'));
    auto fine = s.client()->Get("/healthz", many);
    ASSERT_TRUE(fine);
    EXPECT_EQ(fine->status, 200);
    // A request target over 8 KiB: 414, also when the line goes on far longer.
    expectJsonError(s.client()->Get(("/healthz?q=" + big).c_str()), 414, "uri_too_long");
    expectJsonError(s.client()->Get(("/healthz?q=" + std::string(100000, 'c')).c_str()), 414,
                    "uri_too_long");

    // A flood of header lines (httplib alone keeps them all in memory: 300 MB of them took
    // 800 MB of RSS): the server answers 431 and closes after the limit, long before 64 MB.
    int fd = connectTo(s.port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(sendAll(fd, "GET /healthz HTTP/1.1\r\nHost: x\r\n"));
    std::string lines;
    for (int i = 0; i < 10000; ++i) lines += "X-Flood: 0123456789abcdef0123456789abcdef\r\n";
    std::size_t sent = 0;
    while (sent < (std::size_t(64) << 20) && sendAll(fd, lines)) sent += lines.size();
    EXPECT_LT(sent, std::size_t(64) << 20) << "the server kept reading header lines";
    ::close(fd);
    EXPECT_GE(metric(s, "probe_http_refused_total{reason=\"header_too_large\"}"), 3);
    EXPECT_EQ(healthz(s)["status"], "ok");
    EXPECT_EQ(s.stop(), 0);
}

// Reads what the server answers on `fd` until it closes (or `limit` passes); the seconds it took.
double readAnswer(int fd, std::string& answer, int limitS = 20) {
    timeval tv{limitS, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    const auto start = std::chrono::steady_clock::now();
    char buf[4096];
    ssize_t n;
    while ((n = ::recv(fd, buf, sizeof buf, 0)) > 0) answer.append(buf, std::size_t(n));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// What a client gets that sends `head` at once, then `slow` a byte every 200 ms, reading until
// the server closes (or 20 s pass); and how long that took.
struct Trickled {
    std::string answer;
    double seconds = 0;
};
Trickled trickle(int port, const std::string& head, const std::string& slow) {
    Trickled out;
    const int fd = connectTo(port);
    if (fd < 0 || !sendAll(fd, head)) return out;
    std::atomic<bool> stop{false};
    std::thread sender([&] {
        for (char c : slow) {
            if (stop || !sendAll(fd, std::string(1, c))) return;
            std::this_thread::sleep_for(200ms);
        }
    });
    out.seconds = readAnswer(fd, out.answer);
    stop = true;
    sender.join();
    ::close(fd);
    return out;
}

// A client that sends a byte now and then never waits past the limit between two reads, so
// only the deadlines on what is received cut it off: 408 after --header-timeout-s for the
// headers, and for a body after a grace of as long, extended by the bytes received at
// --min-upload-rate-kb.
TEST_F(Faults, TricklingClientsAreCutOffWith408) {
    const fs::path cache = dir_ / "cache";
    ServerProcess s(cache, {"--renderer", "none", "--read-timeout", "30", "--header-timeout-s", "1",
                            "--min-upload-rate-kb", "1"});
    ASSERT_TRUE(s.started()) << s.log();
    {  // Headers, a byte every 200 ms.
        const Trickled t = trickle(
            s.port(), "", "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: " + std::string(200, 'z'));
        EXPECT_EQ(t.answer.rfind("HTTP/1.1 408", 0), 0u) << t.answer;
        EXPECT_NE(t.answer.find("request_timeout"), std::string::npos) << t.answer;
        EXPECT_LT(t.seconds, 6.0);
    }
    {  // A 2 KiB body at 5 bytes/s: its deadline is the grace of 1 s, extended by what
       // arrives at 1 KiB/s (5 bytes a second earn 5 ms a second), not by the declared length.
        const Trickled t = trickle(s.port(),
                                   "POST /v1/probes HTTP/1.1\r\nHost: x\r\nContent-Type: "
                                   "application/octet-stream\r\nContent-Length: 2048\r\n\r\n",
                                   std::string(2048, 'p'));
        EXPECT_EQ(t.answer.rfind("HTTP/1.1 408", 0), 0u) << t.answer;
        EXPECT_GT(t.seconds, 0.9);
        EXPECT_LT(t.seconds, 4.0);
    }
    EXPECT_EQ(metric(s, "probe_http_refused_total{reason=\"timeout\"}"), 2);
    EXPECT_EQ(objectFiles(cache), 0u);
    // An upload at full speed is not affected.
    auto r = post(s, makeHdr(64, 32, 9));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 201);
    EXPECT_EQ(s.stop(), 0);
}

// An uncompressed 256x128 PFM (~384 KiB, over the file size limit below); `base` and
// `period` make its bytes.
std::string bigPfm(float base, int period) {
    std::string pfm = "PF\n256 128\n-1.0\n";
    std::vector<float> v(256 * 128 * 3);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = base + 0.001f * float(i % period);
    pfm.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    return pfm;
}

// A server whose files may not exceed 200 KiB (RLIMIT_FSIZE, inherited through fork; this
// process keeps its own limit).
std::unique_ptr<ServerProcess> serverWithFileSizeLimit(const fs::path& cache) {
    rlimit old{};
    if (::getrlimit(RLIMIT_FSIZE, &old) != 0) return nullptr;
    rlimit small = old;
    small.rlim_cur = 200 * 1024;
    if (::setrlimit(RLIMIT_FSIZE, &small) != 0) return nullptr;
    auto s = std::make_unique<ServerProcess>(cache, std::vector<std::string>{"--renderer", "none"});
    ::setrlimit(RLIMIT_FSIZE, &old);
    return s;
}

// A "full" store without root: RLIMIT_FSIZE on the server process (inherited through fork),
// so that cache files over the limit fail with EFBIG. The server must not die of SIGXFSZ.
TEST_F(Faults, FileSizeLimitFailsWritesButNotTheServer) {
    const fs::path cache = dir_ / "cache";
    const std::string pfm = bigPfm(0.1f, 1000);
    auto s = serverWithFileSizeLimit(cache);
    ASSERT_TRUE(s && s->started()) << (s ? s->log() : "getrlimit/setrlimit failed");

    auto r = post(*s, pfm);
    ASSERT_TRUE(r) << "the server died: " << s->log();
    expectUnstored(r);
    EXPECT_EQ(essence(r->body), fresh(pfm));
    EXPECT_TRUE(s->alive());
    EXPECT_GE(metric(*s, "probe_cache_write_failures_total"), 1);
    auto g = s->client()->Get(("/v1/probes/" + probe::sha256Hex(pfm)).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 200);
    expectStoreIntact(cache);
    EXPECT_EQ(s->stop(), 0);
}

// A store that refuses only large files (here RLIMIT_FSIZE: EFBIG; a full disk: ENOSPC) is
// degraded: /healthz's tiny probe would pass, so the failed real write is what counts, until a
// file as large fits again (then the probe reserves that size and passes).
TEST_F(Faults, FileSizeLimitDegradesHealthUntilABigWriteFits) {
    const fs::path cache = dir_ / "cache";
    const std::string pfm = bigPfm(0.2f, 997);
    auto s = serverWithFileSizeLimit(cache);
    ASSERT_TRUE(s && s->started()) << (s ? s->log() : "getrlimit/setrlimit failed");
    json h = healthz(*s);
    EXPECT_EQ(h["status"], "ok") << h.dump();
    EXPECT_EQ(h["cache"]["last_write_error"], "") << h.dump();
    EXPECT_EQ(h["cache"]["write_failures"], 0) << h.dump();

    auto r = post(*s, pfm);
    ASSERT_TRUE(r) << "the server died: " << s->log();
    expectUnstored(r);
    h = healthz(*s);
    EXPECT_EQ(h["status"], "degraded") << h.dump();
    EXPECT_EQ(h["cache"]["writable"], false) << h.dump();
    EXPECT_EQ(h["cache"]["last_write_error"], std::generic_category().message(EFBIG)) << h.dump();
    EXPECT_GE(h["cache"]["write_failures"].get<int>(), 1) << h.dump();
    EXPECT_EQ(metric(*s, "probe_cache_store_up{backend=\"disk\"}"), 0.0);

    // Answers still come; small writes work but prove nothing about big ones.
    auto g = s->client()->Get(("/v1/probes/" + probe::sha256Hex(pfm)).c_str());
    ASSERT_TRUE(g);
    EXPECT_EQ(g->status, 200);
    auto small1 = post(*s, makeHdr(32, 16, 21));
    ASSERT_TRUE(small1);
    EXPECT_EQ(small1->status, 201) << small1->body;
    h = healthz(*s);
    EXPECT_EQ(h["status"], "degraded") << h.dump();
    EXPECT_FALSE(h["cache"]["last_write_error"].get<std::string>().empty()) << h.dump();

    // The limit lifted: a file as large fits again, healthy at the next check.
    rlimit own{};  // this process's limit, which the server's was lowered from
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &own), 0);
    ASSERT_EQ(::prlimit(s->pid(), RLIMIT_FSIZE, &own, nullptr), 0) << std::strerror(errno);
    h = healthz(*s);
    EXPECT_EQ(h["status"], "ok") << h.dump();
    EXPECT_EQ(h["cache"]["writable"], true) << h.dump();
    EXPECT_EQ(h["cache"]["last_write_error"], "") << h.dump();
    EXPECT_EQ(metric(*s, "probe_cache_store_up{backend=\"disk\"}"), 1.0);
    EXPECT_TRUE(s->alive());
    expectStoreIntact(cache);
    EXPECT_EQ(s->stop(), 0);
}
