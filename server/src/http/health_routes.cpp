// GET /healthz and GET /metrics: what the server holds, from the cache to the connections.
#include "http/app.h"
#include "http/errors.h"

namespace probe::server {

void App::healthz(const httplib::Request&, httplib::Response& res) {
    // An enabled disk cache that cannot be written: answers still come (computed, or from
    // memory), but new results are not durable. "degraded" until a write works again. For the
    // disk store "writable" covers real writes: a failed put (ENOSPC, EFBIG, ...) counts until
    // a write as large works (DiskStore::writable); stats after it, which may clear that.
    const bool writable = cache_.writable();
    const CacheStats s = cache_.stats();
    const bool degraded = options_.diskCacheMb > 0 && !writable;
    const TransportStats t = transportStats();
    nlohmann::json j = {
        {"status", degraded ? "degraded" : "ok"},
        // No file system path: an anonymous client learns nothing of the host's layout (the
        // start-up log names the cache directory and the web root for operators).
        {"cache",
         {{"writable", writable},
          {"memory_bytes", s.memoryBytes},
          {"memory_entries", s.memoryEntries},
          {"disk_bytes", s.disk.bytes},
          {"disk_entries", s.disk.entries}}},
        {"renderer", service_.rendererStatus()},
        {"web", {{"page", statics_.hasPage()}}},
        {"queue",
         {{"pending", service_.pendingComputations()},
          {"running", service_.runningComputations()},
          {"limit", options_.queue}}},
        {"pixels",
         {{"bytes_in_use", service_.pixelBudget().used()},
          {"peak_bytes", service_.pixelBudget().peak()},
          {"budget_bytes", service_.pixelBudget().limit()}}},
        {"connections",
         {{"open", t.connections},
          {"limit", t.maxConnections},
          {"body_bytes", t.bodyBytes},
          {"body_budget_bytes", t.bodyBudget}}},
    };
    j["cache"]["backend"] = std::string(cache_.store().backend());
    if (!cache_.remote()) {
        j["cache"]["last_write_error"] = s.disk.lastWriteError;  // "" when writes work
        j["cache"]["write_failures"] = s.disk.writeFailures;
    }
    if (cache_.remote()) {
        // A shared store (Redis) that does not answer: answers still come (from memory, or
        // computed here), but replicas no longer share them. "degraded" until it answers.
        const bool reachable = cache_.reachable();
        j["cache"]["location"] = cache_.store().location();
        j["cache"]["reachable"] = reachable;
        j["cache"]["writable"] = cache_.writable();
        j["cache"]["errors"] = s.disk.errors;
        j["cache"]["last_error"] = s.disk.lastWriteError;  // e.g. "connect: Connection refused"
        j["status"] = reachable ? "ok" : "degraded";
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(dumpJson(j) + "\n", "application/json");
}

void App::metrics(const httplib::Request&, httplib::Response& res) {
    const CacheStats s = cache_.stats();
    const TransportStats t = transportStats();
    auto d = [](std::uint64_t v) { return static_cast<double>(v); };
    // The store tier is labelled by its backend: tier="disk" (output unchanged for the default
    // disk cache) or tier="redis", whose hits are the lookups Redis answered.
    const std::string store(cache_.store().backend());
    std::vector<Sample> samples = {
        {"probe_cache_hits_total",
         MetricType::Counter,
         "Cache lookups answered, by tier.",
         {{"tier", "memory"}},
         d(s.memoryHits)},
        {"probe_cache_hits_total", MetricType::Counter, "", {{"tier", store}}, d(s.diskHits)},
        {"probe_cache_misses_total",
         MetricType::Counter,
         "Cache lookups found in neither tier.",
         {},
         d(s.misses)},
        {"probe_cache_bytes",
         MetricType::Gauge,
         "Bytes held by each cache tier.",
         {{"tier", "memory"}},
         d(s.memoryBytes)},
        {"probe_cache_bytes", MetricType::Gauge, "", {{"tier", store}}, d(s.disk.bytes)},
        {"probe_cache_entries",
         MetricType::Gauge,
         "Entries held by each cache tier.",
         {{"tier", "memory"}},
         d(s.memoryEntries)},
        {"probe_cache_entries", MetricType::Gauge, "", {{"tier", store}}, d(s.disk.entries)},
        {"probe_cache_evictions_total",
         MetricType::Counter,
         "Entries evicted to fit the bound.",
         {{"tier", "memory"}},
         d(s.memoryEvictions)},
        {"probe_cache_evictions_total",
         MetricType::Counter,
         "",
         {{"tier", store}},
         d(s.disk.evictions)},
        {"probe_cache_corrupt_total",
         MetricType::Counter,
         "Disk entries found damaged (checksum, length) and dropped.",
         {},
         d(s.disk.corrupt)},
        {"probe_cache_write_failures_total",
         MetricType::Counter,
         "Disk writes that failed.",
         {},
         d(s.disk.writeFailures)},
        {"probe_cache_store_up",
         MetricType::Gauge,
         "1 when the cache's store tier (disk, or a shared Redis) answered its last round trip.",
         {{"backend", std::string(cache_.store().backend())}},
         cache_.writable() ? 1.0 : 0.0},
        {"probe_cache_store_errors_total",
         MetricType::Counter,
         "Failed round trips to a remote store (unreachable, timeouts, error replies).",
         {},
         d(s.disk.errors)},
        {"probe_queue_pending",
         MetricType::Gauge,
         "Computations running or waiting.",
         {},
         d(service_.pendingComputations())},
        {"probe_queue_running",
         MetricType::Gauge,
         "Computations running.",
         {},
         d(service_.runningComputations())},
        {"probe_http_connections",
         MetricType::Gauge,
         "Client connections held (receiving, being answered, or idle between requests).",
         {},
         d(t.connections)},
        {"probe_http_sending_connections",
         MetricType::Gauge,
         "Connections whose client has not yet taken all of its response (the event loop "
         "sends the rest; --write-timeout closes one that takes nothing).",
         {},
         d(t.sending)},
        {"probe_http_body_bytes",
         MetricType::Gauge,
         "Bytes of request bodies held in memory (received, not yet answered).",
         {},
         d(t.bodyBytes)},
    };
    if (cache_.remote()) {
        // A remote store's bytes, entries and evictions are not known here, and a false 0 is
        // worse than no series, so those are omitted. DBSIZE and INFO's used_memory and
        // evicted_keys cover the whole database or server (other prefixes, other tenants),
        // counting our prefix means a SCAN of the keyspace (O(keys), and a scrape that waits
        // on a Redis that is down), and TTL expiry is Redis's own. Only hits are ours.
        std::erase_if(samples, [&](const Sample& x) {
            return x.name != "probe_cache_hits_total" && x.labels == Labels{{"tier", store}};
        });
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(metrics_.render(samples), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace probe::server
