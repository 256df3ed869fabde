// A 201 means stored: real probe-server processes whose cache writes fail, and what their
// answers, /healthz, their log and a restart on the same folder say.
//   - each write of an upload's batch failing in turn (--debug-disk-fail: the image, the
//     result, the record, every folder fsync): the answer (201 + Location only when the image
//     and the record are durable, else 200 with `stored: false` and X-Probe-Stored: false),
//     /healthz degraded with that error, one log line for the change, and after a restart
//     every 201 served and nothing else;
//   - a real full disk: a small tmpfs as the cache folder (root only: skipped with a message
//     otherwise), filled by uploads until they fail, then grown again;
//   - a Redis store that does not answer, with no memory tier.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "probe/document.h"
#include "server_process.h"

namespace fs = std::filesystem;
using nlohmann::json;
using probe::test::healthz;
using probe::test::makeHdr;
using probe::test::makeTempDir;
using probe::test::metric;
using probe::test::ServerProcess;

namespace {

httplib::Result upload(const ServerProcess& s, const std::string& bytes) {
    return s.client()->Post("/v1/probes", bytes, "application/octet-stream");
}

// An uncompressed 128x64 float PFM (96 KiB); `seed` makes its bytes.
std::string pfm(int seed) {
    std::string out = "PF\n128 64\n-1.0\n";
    std::vector<float> v(128 * 64 * 3);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.1f + 0.001f * float((i * 7 + seed) % 991);
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    return out;
}

// How many lines of the server's log carry `text`.
int logLines(const ServerProcess& s, const std::string& text) {
    std::istringstream in(s.log());
    int n = 0;
    for (std::string line; std::getline(in, line);)
        if (line.find(text) != std::string::npos) ++n;
    return n;
}

// Whether an upload's answer says the probe is stored (X-Probe-Stored), checked against the
// rest of it: 201 + Location for a probe this upload stored, 200 without Location for one
// stored before (neither with a `stored` member), and 200 without Location with
// `stored: false` for one the store refused. Any other combination fails the test.
bool answeredStored(const httplib::Result& r, const std::string& id) {
    EXPECT_TRUE(r) << "no response";
    if (!r) return false;
    const json doc = json::parse(r->body, nullptr, false);
    EXPECT_TRUE(doc.is_object()) << r->body;
    EXPECT_EQ(doc.value("id", ""), id);
    const std::string header = r->get_header_value("X-Probe-Stored");
    EXPECT_TRUE(header == "true" || header == "false") << header;
    const bool stored = header == "true";
    if (r->status == 201) {
        EXPECT_EQ(r->get_header_value("Location"), "/v1/probes/" + id);
        EXPECT_TRUE(stored);
    } else {
        EXPECT_EQ(r->status, 200) << r->body;
        EXPECT_FALSE(r->has_header("Location"));
    }
    if (stored)
        EXPECT_FALSE(doc.contains("stored")) << r->body;
    else
        EXPECT_EQ(doc.value("stored", true), false) << r->body;
    return stored;
}

int getStatus(const ServerProcess& s, const std::string& id) {
    auto r = s.client()->Get(("/v1/probes/" + id).c_str());
    return r ? r->status : -1;
}

class StorageTruth : public ::testing::Test {
  protected:
    void SetUp() override { dir_ = makeTempDir("probe-storage-truth"); }
    void TearDown() override {
        if (mounted_) ::umount2(mounted_->c_str(), MNT_DETACH);
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    fs::path dir_;
    std::optional<fs::path> mounted_;
};

struct FailurePoint {
    const char* what;        // --debug-disk-fail
    bool uploadStored;       // whether the image and the record are still durable
    const char* error;       // /healthz's last_write_error
};

}  // namespace

TEST_F(StorageTruth, EachWriteOfTheBatchFailingIsToldAndNothingUnstoredSurvivesARestart) {
    const FailurePoint points[] = {
        {"bytes", false, "No space left on device"},
        {"result", true, "No space left on device"},  // a result can be computed again
        {"record", false, "No space left on device"},
        {"folder", false, "Input/output error"},
    };
    for (const FailurePoint& point : points) {
        SCOPED_TRACE(std::string("failing: ") + point.what);
        const fs::path cache = dir_ / point.what;
        const std::string first = makeHdr(64, 32, 100), second = makeHdr(64, 32, 101);
        const std::string idFirst = probe::sha256Hex(first), idSecond = probe::sha256Hex(second);
        bool storedFirst = false, storedSecond = false;
        {
            ServerProcess s(cache, {"--renderer", "none", "--debug-disk-fail", point.what});
            ASSERT_TRUE(s.started()) << s.log();
            EXPECT_EQ(healthz(s)["status"], "degraded");  // its check writes too
            storedFirst = answeredStored(upload(s, first), idFirst);
            EXPECT_EQ(storedFirst, point.uploadStored);
            const json h = healthz(s);
            EXPECT_EQ(h["status"], "degraded") << h.dump();
            EXPECT_EQ(h["cache"]["writable"], false) << h.dump();
            EXPECT_EQ(h["cache"]["last_write_error"], point.error) << h.dump();
            // The same probe again, and another: answered the same way, still one log line.
            EXPECT_EQ(answeredStored(upload(s, first), idFirst), point.uploadStored);
            storedSecond = answeredStored(upload(s, second), idSecond);
            EXPECT_EQ(storedSecond, point.uploadStored);
            EXPECT_EQ(logLines(s, "\"cache writes failing\""), 1) << s.log();
            EXPECT_EQ(logLines(s, point.error), 1) << s.log();
            EXPECT_EQ(metric(s, "probe_uploads_unstored_total"), point.uploadStored ? 0 : 3);
            // The process serves what it answered, stored or not, while it lives.
            EXPECT_EQ(getStatus(s, idFirst), 200);
            EXPECT_EQ(s.stop(), 0);
        }
        ServerProcess again(cache, {"--renderer", "none"});
        ASSERT_TRUE(again.started()) << again.log();
        EXPECT_EQ(getStatus(again, idFirst), storedFirst ? 200 : 404);
        EXPECT_EQ(getStatus(again, idSecond), storedSecond ? 200 : 404);
        EXPECT_EQ(again.stop(), 0);
    }
}

TEST_F(StorageTruth, AFullDiskAnswersTruthfullyAndRecovers) {
    const fs::path cache = dir_ / "tmpfs";
    fs::create_directories(cache);
    if (::mount("tmpfs", cache.c_str(), "tmpfs", 0, "size=1m") != 0)
        GTEST_SKIP() << "cannot mount a tmpfs (" << std::strerror(errno)
                     << "): the full-disk case needs root; the injected failures above cover "
                        "each write";
    mounted_ = cache;
    std::vector<std::string> ids;
    std::vector<bool> stored;
    {
        ServerProcess s(cache, {"--renderer", "none"});
        ASSERT_TRUE(s.started()) << s.log();
        // 96 KiB images: the 1 MiB tmpfs holds a few, then writes fail with ENOSPC.
        bool failedYet = false;
        for (int i = 0; i < 14; ++i) {
            const std::string bytes = pfm(i);
            ids.push_back(probe::sha256Hex(bytes));
            stored.push_back(answeredStored(upload(s, bytes), ids.back()));
            if (!stored.back() && !failedYet) {
                failedYet = true;
                const json h = healthz(s);
                EXPECT_EQ(h["status"], "degraded") << h.dump();
                EXPECT_EQ(h["cache"]["last_write_error"], "No space left on device") << h.dump();
            }
        }
        ASSERT_TRUE(failedYet) << "the tmpfs never filled up";
        EXPECT_TRUE(stored.front()) << "the first upload fits an empty 1 MiB tmpfs";
        EXPECT_EQ(healthz(s)["status"], "degraded");
        EXPECT_EQ(logLines(s, "\"cache writes failing\""), 1) << s.log();
        EXPECT_GE(metric(s, "probe_uploads_unstored_total"), 1);

        // More room: the next health check finds that a file as large as the failed ones fits.
        ASSERT_EQ(::mount("tmpfs", cache.c_str(), "tmpfs", MS_REMOUNT, "size=16m"), 0)
            << std::strerror(errno);
        EXPECT_EQ(healthz(s)["status"], "ok");
        EXPECT_EQ(healthz(s)["cache"]["last_write_error"], "");
        EXPECT_EQ(logLines(s, "\"cache writes work again\""), 1) << s.log();
        EXPECT_EQ(s.stop(), 0);
    }
    ServerProcess again(cache, {"--renderer", "none"});
    ASSERT_TRUE(again.started()) << again.log();
    for (std::size_t i = 0; i < ids.size(); ++i)
        EXPECT_EQ(getStatus(again, ids[i]), stored[i] ? 200 : 404) << "upload " << i;
    EXPECT_EQ(again.stop(), 0);
}

// A shared store that does not answer and no memory tier: the upload is answered, unstored,
// and the same server does not pretend to have it afterwards.
TEST_F(StorageTruth, AnUnreachableRedisWithoutMemoryStoresNothingAndSaysSo) {
    const int nobody = probe::test::freePort();  // nothing listens there
    ServerProcess s(dir_ / "redis", {"--renderer", "none", "--cache-mb", "0", "--cache",
                                     "redis://127.0.0.1:" + std::to_string(nobody)});
    ASSERT_TRUE(s.started()) << s.log();
    const std::string bytes = makeHdr(64, 32, 7);
    EXPECT_FALSE(answeredStored(upload(s, bytes), probe::sha256Hex(bytes)));
    EXPECT_EQ(getStatus(s, probe::sha256Hex(bytes)), 404);
    const json h = healthz(s);
    EXPECT_EQ(h["status"], "degraded") << h.dump();
    EXPECT_EQ(h["cache"]["reachable"], false) << h.dump();
    EXPECT_EQ(logLines(s, "\"cache store unreachable\""), 1) << s.log();
    EXPECT_EQ(metric(s, "probe_uploads_unstored_total"), 1);
    EXPECT_EQ(s.stop(), 0);
}
