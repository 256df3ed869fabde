// ProbeService without sockets: created/known, stored parameters, failures never stored,
// restart over the same cache folder, coalescing of concurrent identical requests, and
// previews (a fake renderer) under the pixel budget and the deadline.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <latch>
#include <thread>

#include <nlohmann/json.hpp>

#include "probe/document.h"
#include "probe/error.h"
#include "service/service.h"

namespace fs = std::filesystem;
using namespace probe::server;
using nlohmann::json;

namespace {

// A little-endian PFM equirect (2:1), `seed` makes it unique; `nan` puts a NaN in one texel.
std::string pfm(int seed, bool nan = false) {
    const int w = 16, h = 8;
    std::string s = "PF\n" + std::to_string(w) + " " + std::to_string(h) + "\n-1.0\n";
    std::vector<float> v(std::size_t(w) * h * 3);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.1f + 0.01f * float(i % 17) + 0.1f * float(seed);
    if (nan) v[5] = std::nanf("");
    s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
    return s;
}

struct Fixture : ::testing::Test {
    fs::path dir;
    void SetUp() override {
        std::string tmpl = (fs::temp_directory_path() / "probe-service-XXXXXX").string();
        dir = mkdtemp(tmpl.data());
    }
    void TearDown() override { fs::remove_all(dir); }
    CacheConfig config() const { return {dir, 1 << 20, 1 << 24}; }
};

using Service = Fixture;

json doc(const ProbeReply& r) { return json::parse(*r.body); }

// A PreviewRenderer without GL: each render sleeps delayMs, counts itself and how many run at
// once, and notes the pixel budget's use while it runs. Its options are the query as given
// (different queries: different previews); it holds bufferBytes and decodes the image.
struct FakeRenderer final : PreviewRenderer {
    std::atomic<unsigned> delayMs{0};
    std::uint64_t bufferBytes = 1000;
    const PixelBudget* budget = nullptr;
    std::atomic<int> renders{0}, running{0}, maxRunning{0};
    std::atomic<std::uint64_t> maxUsedWhileRendering{0};

    std::string status() const override { return "ok"; }
    struct Options final : PreviewOptions {
        std::string text;
        std::uint64_t bytes = 0;
        std::string canonical() const override { return text; }
        Footprint footprint() const override { return {bytes, true}; }
    };
    std::unique_ptr<const PreviewOptions> parseOptions(const probe::KeyValues& query) const override {
        auto options = std::make_unique<Options>();
        for (const auto& [k, v] : query) options->text += k + "=" + v + "&";
        options->bytes = bufferBytes;
        return options;
    }
    std::string renderPng(const PreviewRequest& request) override {
        ++renders;
        const int now = ++running;
        for (int seen = maxRunning; now > seen && !maxRunning.compare_exchange_weak(seen, now);) {}
        if (budget) {
            const std::uint64_t used = budget->used();
            for (std::uint64_t seen = maxUsedWhileRendering;
                 used > seen && !maxUsedWhileRendering.compare_exchange_weak(seen, used);) {}
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(delayMs.load()));
        --running;
        return "png of " + request.id;
    }
};

constexpr std::uint64_t kPfmPixelBytes = 16 * 8 * 3 * sizeof(float);  // pfm(): 16 x 8 float RGB

}  // namespace

TEST_F(Service, UploadKnownAndStoredParameters) {
    Cache cache(config());
    Metrics metrics;
    ProbeService service(cache, metrics, ServiceConfig{});
    const std::string bytes = pfm(1);
    const std::string id = probe::sha256Hex(bytes);

    ProbeReply first = service.upload({bytes}, {{"order", "1"}});
    EXPECT_TRUE(first.created);
    EXPECT_EQ(first.id, id);
    EXPECT_EQ(first.source, ResultSource::Computed);
    EXPECT_EQ(first.contentType, "application/json");
    EXPECT_EQ(doc(first)["order"], 1);
    EXPECT_EQ(first.etag, quotedEtag(*first.body));

    ProbeReply again = service.upload({bytes}, {{"order", "1"}});
    EXPECT_FALSE(again.created);
    EXPECT_EQ(again.source, ResultSource::Memory);
    EXPECT_EQ(*again.body, *first.body);

    EXPECT_EQ(doc(service.get(id, {}))["order"], 1);  // the upload's parameters
    ProbeReply paper = service.get(id, {{"frame", "paper"}});
    EXPECT_EQ(doc(paper)["frame"], "paper");
    EXPECT_EQ(doc(paper)["order"], 1);
    EXPECT_EQ(service.get(id, {{"format", "glsl"}}).contentType, "text/plain; charset=utf-8");
    // Every format comes from the bundle of one computation, filament too.
    EXPECT_EQ(doc(service.get(id, {{"format", "filament"}}))["frame"], "filament");
    EXPECT_EQ(metrics.counter("probe_computations_total", {{"outcome", "ok"}}), 2.0);
}

TEST_F(Service, FailuresAreThrownAndNeverStored) {
    Cache cache(config());
    Metrics metrics;
    ProbeService service(cache, metrics, ServiceConfig{});
    const std::string bad = pfm(2, true);
    for (int i = 0; i < 2; ++i) {
        try {
            service.upload({bad}, {});
            FAIL() << "a NaN texel must be refused";
        } catch (const probe::Error& e) {
            EXPECT_EQ(e.kind(), probe::ErrorKind::Unusable);
        }
    }
    EXPECT_EQ(metrics.counter("probe_computations_total", {{"outcome", "unusable"}}), 2.0);
    EXPECT_EQ(cache.stats().disk.entries, 0u);
    try {
        service.get(probe::sha256Hex(bad), {});
        FAIL();
    } catch (const ServiceError& e) {
        EXPECT_EQ(e.kind(), ServiceErrorKind::NotFound);
    }
    EXPECT_THROW(service.get("../etc/passwd", {}), ServiceError);
    EXPECT_THROW(service.upload({pfm(3)}, {{"order", "9"}}), probe::Error);
    EXPECT_THROW(service.upload({""}, {}), ServiceError);
    EXPECT_THROW(service.upload({pfm(3), pfm(4)}, {}), ServiceError);  // neither 1 nor 6 parts
    try {
        service.preview(probe::sha256Hex(pfm(3)), {});
        FAIL();
    } catch (const ServiceError& e) {
        EXPECT_EQ(e.kind(), ServiceErrorKind::NotFound);
    }
}

TEST_F(Service, RestartServesFromDiskAndRecomputesOtherParameters) {
    const std::string bytes = pfm(5);
    const std::string id = probe::sha256Hex(bytes);
    std::string body;
    {
        Cache cache(config());
        Metrics metrics;
        ProbeService service(cache, metrics, ServiceConfig{});
        body = *service.upload({bytes}, {}).body;
    }
    Cache cache(config());
    Metrics metrics;
    ProbeService service(cache, metrics, ServiceConfig{});
    ProbeReply r = service.get(id, {});
    EXPECT_EQ(r.source, ResultSource::Disk);
    EXPECT_EQ(*r.body, body);
    EXPECT_FALSE(service.upload({bytes}, {}).created);
    // A new parameter set is computed from the stored bytes.
    EXPECT_EQ(service.get(id, {{"order", "1"}}).source, ResultSource::Computed);
    // A damaged result is recomputed, never served.
    const probe::RequestParams defaults = probe::parseParams(probe::KeyValues{});
    fs::path file = cache.disk().pathFor(resultKey(id, defaults));
    cache.memory().erase(resultKey(id, defaults));
    fs::resize_file(file, fs::file_size(file) - 3);
    ProbeReply again = service.get(id, {});
    EXPECT_EQ(again.source, ResultSource::Computed);
    EXPECT_EQ(json::parse(*again.body)["coefficients"], json::parse(body)["coefficients"]);
    EXPECT_EQ(cache.stats().disk.corrupt, 1u);
}

// A result stored by a build whose computation gave other numbers (under the key without the
// result version) is not served: the request is computed again from the stored bytes.
TEST_F(Service, AResultOfAnOlderComputationIsNotServed) {
    const std::string bytes = pfm(7);
    const std::string id = probe::sha256Hex(bytes);
    const probe::RequestParams defaults = probe::parseParams(probe::KeyValues{});
    std::string body;
    {
        Cache cache(config());
        Metrics metrics;
        ProbeService service(cache, metrics, ServiceConfig{});
        body = *service.upload({bytes}, {}).body;
        const std::string oldKey = "result/" + id + "?" + probe::canonicalParams(defaults);
        ASSERT_NE(oldKey, resultKey(id, defaults));
        json stale = json::parse(body);
        stale["coefficients"][0] = {1.0, 2.0, 3.0};
        ASSERT_TRUE(cache.disk().put(oldKey, stale.dump()));
        cache.disk().erase(resultKey(id, defaults));
    }
    Cache cache(config());
    Metrics metrics;
    ProbeService service(cache, metrics, ServiceConfig{});
    const ProbeReply r = service.get(id, {});
    EXPECT_EQ(r.source, ResultSource::Computed);
    EXPECT_EQ(json::parse(*r.body)["coefficients"], json::parse(body)["coefficients"]);
}

TEST_F(Service, ConcurrentIdenticalRequestsComputeOnce) {
    Cache cache(config());
    Metrics metrics;
    ServiceConfig sc;
    sc.computeDelayMs = 300;
    ProbeService service(cache, metrics, sc);
    const std::string bytes = pfm(6);
    std::vector<std::thread> threads;
    std::atomic<int> created{0};
    std::latch start(8);
    for (int i = 0; i < 8; ++i)
        threads.emplace_back([&] {
            start.arrive_and_wait();
            if (service.upload({bytes}, {}).created) ++created;
        });
    for (auto& t : threads) t.join();
    EXPECT_EQ(created.load(), 1);
    EXPECT_EQ(metrics.counter("probe_computations_total", {{"outcome", "ok"}}), 1.0);
    // The others joined the computation in flight or, on a machine so busy that they started
    // after the 300 ms computation had ended, found its result: one computation for eight
    // lookups either way, and at least one request coalesced.
    double lookups = 0;
    for (const char* source : {"memory", "disk", "computed", "coalesced"})
        lookups += metrics.counter("probe_result_lookups_total", {{"source", source}});
    EXPECT_EQ(lookups, 8.0);
    const double coalesced = metrics.counter("probe_coalesced_requests_total");
    EXPECT_GE(coalesced, 1.0);
    EXPECT_EQ(metrics.counter("probe_result_lookups_total", {{"source", "coalesced"}}), coalesced);
}

TEST_F(Service, FullQueueIsOverloaded) {
    Cache cache(config());
    Metrics metrics;
    ServiceConfig sc;
    sc.computeDelayMs = 500;
    sc.queue = 1;
    sc.computeThreads = 1;
    ProbeService service(cache, metrics, sc);
    std::thread busy([&] { service.upload({pfm(7)}, {}); });
    while (service.pendingComputations() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    try {
        service.upload({pfm(8)}, {});
        FAIL() << "the queue holds one computation";
    } catch (const ServiceError& e) {
        EXPECT_EQ(e.kind(), ServiceErrorKind::Overloaded);
    }
    busy.join();
    EXPECT_TRUE(service.upload({pfm(8)}, {}).created);  // room again
}

TEST_F(Service, PreviewPastTheDeadlineIs504AndNotCached) {
    Cache cache(config());
    Metrics metrics;
    FakeRenderer fake;
    ServiceConfig sc;
    sc.deadlineMs = 200;
    ProbeService service(cache, metrics, sc, &fake);
    const std::string id = service.upload({pfm(9)}, {}).id;
    fake.delayMs = 500;
    for (int i = 1; i <= 2; ++i) {
        try {
            service.preview(id, {});
            FAIL() << "a render of 500 ms is past a deadline of 200 ms";
        } catch (const ServiceError& e) {
            EXPECT_EQ(e.kind(), ServiceErrorKind::Deadline);
            EXPECT_EQ(e.code(), "deadline_exceeded");
        }
        EXPECT_EQ(fake.renders.load(), i) << "the late preview was not cached: rendered again";
    }
    EXPECT_EQ(metrics.counter("probe_deadline_exceeded_total"), 2.0);
    EXPECT_EQ(service.pixelBudget().used(), 0u);
    // In time it is cached as usual.
    fake.delayMs = 0;
    EXPECT_EQ(service.preview(id, {}).source, ResultSource::Computed);
    ProbeReply cached = service.preview(id, {});
    EXPECT_EQ(cached.source, ResultSource::Memory);
    EXPECT_EQ(*cached.body, "png of " + id);
    EXPECT_EQ(fake.renders.load(), 3);
    EXPECT_EQ(metrics.counter("probe_deadline_exceeded_total"), 2.0);
}

TEST_F(Service, PreviewHoldsItsPixelLeaseWhileRendering) {
    Cache cache(config());
    Metrics metrics;
    FakeRenderer fake;
    fake.bufferBytes = 256 * 256 * 4;
    ServiceConfig sc;
    sc.pixelBudgetBytes = 64 << 20;
    ProbeService service(cache, metrics, sc, &fake);
    fake.budget = &service.pixelBudget();
    const std::string id = service.upload({pfm(10)}, {}).id;
    ASSERT_EQ(service.pixelBudget().used(), 0u);
    fake.delayMs = 300;
    std::thread render([&] { EXPECT_EQ(service.preview(id, {}).source, ResultSource::Computed); });
    while (fake.running == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // The decoded probe (from its header) and the renderer's own buffers.
    EXPECT_GE(service.pixelBudget().used(), kPfmPixelBytes + fake.bufferBytes);
    render.join();
    EXPECT_EQ(fake.maxUsedWhileRendering.load(), kPfmPixelBytes + fake.bufferBytes);
    EXPECT_EQ(service.pixelBudget().used(), 0u);
    EXPECT_EQ(fake.renders.load(), 1);
}

TEST_F(Service, PreviewsBeyondThePixelBudgetTakeTurns) {
    // Two previews at once (the queue lets two run), in a budget of room for `fit` of them;
    // each run its own probe (the cache folder is shared).
    auto run = [&](std::uint64_t fit, FakeRenderer& fake, int seed) {
        Cache cache(config());
        Metrics metrics;
        fake.bufferBytes = 1'000'000;
        const std::uint64_t one = fake.bufferBytes + kPfmPixelBytes;
        ServiceConfig sc;
        sc.computeThreads = 2;
        sc.pixelBudgetBytes = fit * one + one / 2;
        ProbeService service(cache, metrics, sc, &fake);
        const std::string id = service.upload({pfm(seed)}, {}).id;
        fake.delayMs = 300;
        std::atomic<int> ok{0};
        std::vector<std::thread> threads;
        for (const char* size : {"64", "128"})
            threads.emplace_back([&, size] {
                if (*service.preview(id, {{"size", size}}).body == "png of " + id) ++ok;
            });
        for (auto& t : threads) t.join();
        EXPECT_EQ(ok.load(), 2);
        EXPECT_EQ(fake.renders.load(), 2);
        EXPECT_LE(service.pixelBudget().peak(), service.pixelBudget().limit());
        EXPECT_EQ(service.pixelBudget().used(), 0u);
    };
    FakeRenderer tight;
    run(1, tight, 11);
    EXPECT_EQ(tight.maxRunning.load(), 1) << "the second preview waits for the first's lease";
    FakeRenderer roomy;  // the control: with room for both they do overlap
    run(2, roomy, 12);
    EXPECT_EQ(roomy.maxRunning.load(), 2);
}
