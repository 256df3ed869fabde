#include "service/service.h"

#include <algorithm>
#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <thread>

#include "probe/decode.h"
#include "probe/document.h"
#include "probe/elapsed.h"
#include "probe/error.h"
#include "probe/exports_format.h"
#include "probe/parse_probe_document.h"
#include "probe/probe.h"
#include "probe/probe_id.h"
#include "storage/result_bundle.h"

namespace probe::server {
namespace {

std::span<const std::uint8_t> asBytes(std::string_view s) {
    return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

}  // namespace

std::string quotedEtag(std::string_view body) {
    std::string tag(1, '"');
    tag += sha256Hex(body);
    tag += '"';
    return tag;
}

namespace {

double seconds(std::chrono::steady_clock::duration d) {
    return std::chrono::duration<double>(d).count();
}

std::string kindLabel(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::BadParameter:
            return "bad_parameter";
        case ErrorKind::TooLarge:
            return "too_large";
        case ErrorKind::Undecodable:
            return "undecodable";
        case ErrorKind::Unusable:
            return "unusable";
        case ErrorKind::Internal:
            return "internal";
    }
    return "internal";
}

// The --deadline-s clock of one computation or preview, started when it is constructed
// (before the queue and the pixel budget): past it the work answers 504 and caches nothing.
class Deadline {
  public:
    Deadline(unsigned ms, Metrics& metrics, const char* what)
        : ms_(ms), metrics_(metrics), what_(what), entered_(std::chrono::steady_clock::now()) {}
    bool passed() const {
        return ms_ && std::chrono::steady_clock::now() - entered_ > std::chrono::milliseconds(ms_);
    }
    // Counts probe_deadline_exceeded_total; `when`: "waited past" or "ran past".
    ServiceError error(const char* when) const {
        metrics_.inc("probe_deadline_exceeded_total");
        return ServiceError(ServiceErrorKind::Deadline, "deadline_exceeded",
                            std::string("the ") + what_ + " " + when + " its deadline of " +
                                std::to_string(ms_ / 1000) + " s (--deadline-s); retry later");
    }

  private:
    unsigned ms_;
    Metrics& metrics_;
    const char* what_;
    std::chrono::steady_clock::time_point entered_;
};

}  // namespace

// The answer to an upload the store refused: the probe document with `"stored": false` as its
// last member. A stored probe's answer is the document as GET serves it (same bytes, same
// ETag); `stored` is a fact of this upload, not of the probe's result, so the cached document
// never carries it.
static std::string withUnstored(const std::string& document) {
    const std::size_t close = document.rfind('}');
    if (close == std::string::npos) return document;
    std::string out = document.substr(0, close);
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    out += ",\n  \"stored\": false\n";
    out += document.substr(close);
    return out;
}

std::string metaKey(const std::string& id) { return "probe/" + id; }
std::string bytesKey(const std::string& id) { return "bytes/" + id; }
// The version of the computation behind a stored result, raised whenever the same request
// gives other numbers (2: every layout integrates the basis over each texel), so that a result
// an older build stored (on disk, or in a Redis that replicas share) is computed again from the
// stored bytes instead of served.
constexpr std::string_view kResultVersion = "v2";

std::string resultKey(const std::string& id, const RequestParams& params) {
    return "result/" + std::string(kResultVersion) + "/" + id + "?" + canonicalParams(params);
}

std::string_view sourceName(ResultSource source) {
    switch (source) {
        case ResultSource::Memory:
            return "memory";
        case ResultSource::Disk:
            return "disk";
        case ResultSource::Computed:
            return "computed";
        case ResultSource::Coalesced:
            return "coalesced";
        case ResultSource::Remote:
            return "redis";
    }
    return "computed";
}

// Where a cache hit came from (tier is not None).
static ResultSource sourceOf(CacheTier tier) {
    switch (tier) {
        case CacheTier::Memory:
            return ResultSource::Memory;
        case CacheTier::Remote:
            return ResultSource::Remote;
        default:
            return ResultSource::Disk;
    }
}

std::vector<std::string_view> splitParts(std::string_view bytes,
                                         const std::vector<std::size_t>& sizes) {
    std::vector<std::string_view> parts;
    for (std::size_t size : sizes) {
        if (size > bytes.size()) return {};
        parts.push_back(bytes.substr(0, size));
        bytes.remove_prefix(size);
    }
    if (!bytes.empty()) return {};
    return parts;
}

struct ProbeService::StagedUpload {
    std::string record;  // the stored probe's record (its parameters and part sizes)
    std::string joined;  // six faces, one after the other
    bool started = false;
    std::optional<bool> created;  // set once stored with the result: whether the record was new
    bool stored = true;           // with `created`: whether the image and record are durable
    std::optional<Cache::Pending> bytes, meta;
    // Declared last, so joined first when destroyed (their tasks use the members above).
    std::future<void> bytesWritten, metaWritten;
    void wait() {
        if (bytesWritten.valid()) bytesWritten.get();
        if (metaWritten.valid()) metaWritten.get();
    }
};

ProbeService::ProbeService(Cache& cache, Metrics& metrics, const ServiceConfig& config,
                           PreviewRenderer* renderer)
    : cache_(cache),
      metrics_(metrics),
      config_(config),
      renderer_(renderer),
      gate_(config.queue, config.computeThreads),
      pixels_(config.pixelBudgetBytes) {}

bool ProbeService::validId(std::string_view id) {
    return id.size() == 64 && std::all_of(id.begin(), id.end(), [](char c) {
               return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
           });
}

std::string ProbeService::rendererStatus() const {
    return renderer_ ? renderer_->status() : "not built";
}

RequestParams ProbeService::parseRequest(const KeyValues& query, RequestParams base,
                                         bool faces) const {
    RequestParams params = parseParams(query, std::move(base));
    if (faces) {
        params.probe.layout = Layout::Faces;
    } else if (params.probe.layout == Layout::Faces) {
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "layout=faces needs six multipart fields px nx py ny pz nz");
    }
    params.probe.decode.limits.maxPixels = config_.maxPixels;
    return params;
}

ProbeReply ProbeService::upload(const std::vector<std::string_view>& parts, const KeyValues& query,
                                const KnownId& known) {
    if (parts.size() != 1 && parts.size() != 6)
        throw ServiceError(ServiceErrorKind::BadRequest, "missing_image",
                           "send one image, or six faces px nx py ny pz nz");
    for (std::string_view p : parts)
        if (p.empty())
            throw ServiceError(ServiceErrorKind::BadRequest, "empty_body",
                               "the request carries no image bytes");
    RequestParams params = parseRequest(query, RequestParams{}, parts.size() == 6);
    Timings before;
    std::string id(known.id);
    before.hashMs = known.hashMs;
    if (id.empty()) {
        const auto hashStart = std::chrono::steady_clock::now();
        id = probeId(parts);
        before.hashMs = msSince(hashStart);
    }
    // Only a probe whose result was computed successfully is stored. A new probe's image and
    // record are written ahead once its computation is admitted, while it runs (a failure
    // removes them), and stored with the result in one commit.
    StagedUpload staged;
    const UploadHooks hooks{[&] {
                                if (!isStored(id)) stageUpload(id, params, parts, staged);
                            },
                            [&](const std::string& key, Bytes result) {
                                storeWithUpload(id, params, parts, key, std::move(result), staged);
                            }};
    ProbeReply reply = document(id, params, &parts, before, &hooks);
    Remembered remembered;
    if (staged.created) {
        remembered = {*staged.created, staged.stored};
    } else {
        remembered = remember(id, params, parts, staged);
    }
    reply.created = remembered.created && remembered.stored;
    reply.stored = remembered.stored;
    if (!reply.stored) metrics_.inc("probe_uploads_unstored_total");
    if (!reply.stored && params.format == "json") {
        reply.body = std::make_shared<const std::string>(withUnstored(*reply.body));
        reply.etag = quotedEtag(*reply.body);
    }
    return reply;
}

ProbeReply ProbeService::get(const std::string& id, const KeyValues& query) {
    if (!validId(id))
        throw ServiceError(ServiceErrorKind::BadRequest, "invalid_id",
                           "a probe id is 64 lower-case hex digits (the SHA-256 of the image)");
    StoredProbe stored = loadProbe(id, false);
    RequestParams params = parseRequest(query, stored.params, stored.partSizes.size() == 6);
    return document(id, params, nullptr);
}

ProbeService::StoredProbe ProbeService::loadProbe(const std::string& id, bool needBytes) {
    StoredProbe stored;
    Bytes meta = cache_.get(metaKey(id));
    if (!meta)
        throw ServiceError(ServiceErrorKind::NotFound, "probe_not_found",
                           "no probe with id " + id + " is stored; POST it to /v1/probes");
    try {
        auto j = nlohmann::json::parse(*meta);
        KeyValues kv;
        for (const auto& [k, v] : j.at("params").items()) kv.emplace_back(k, v.get<std::string>());
        stored.params = parseStoredParams(kv);
        stored.partSizes = j.at("parts").get<std::vector<std::size_t>>();
    } catch (const std::exception&) {
        cache_.erase(metaKey(id));
        throw ServiceError(ServiceErrorKind::NotFound, "probe_not_found",
                           "the stored record of probe " + id + " was unreadable; upload it again");
    }
    if (needBytes) {
        // Checked against its id when read from the store (once: the memory tier then keeps it).
        stored.bytes = cache_.getChecked(
            bytesKey(id), [&](std::string_view bytes) { return sha256Hex(bytes) == id; });
        if (!stored.bytes || splitParts(*stored.bytes, stored.partSizes).empty()) {
            if (stored.bytes) cache_.erase(bytesKey(id));
            cache_.erase(metaKey(id));
            throw ServiceError(
                ServiceErrorKind::NotFound, "probe_not_found",
                "the image of probe " + id + " is no longer in the cache; upload it again");
        }
    }
    return stored;
}

void ProbeService::stageUpload(const std::string& id, const RequestParams& params,
                               const std::vector<std::string_view>& parts, StagedUpload& staged) {
    staged.started = true;
    nlohmann::json sizes = nlohmann::json::array();
    for (std::string_view p : parts) sizes.push_back(p.size());
    nlohmann::json kv = nlohmann::json::object();
    for (const auto& [k, v] : paramsToKeyValues(params)) kv[k] = v;
    staged.record = nlohmann::json{{"params", kv}, {"parts", sizes}}.dump();
    if (parts.size() != 1)
        for (std::string_view p : parts) staged.joined.append(p);
    const std::string_view image = parts.size() == 1 ? parts[0] : std::string_view(staged.joined);
    // Two threads: their fsyncs wait for the disk at the same time.
    staged.bytesWritten = std::async(std::launch::async, [this, &staged, image, id] {
        staged.bytes.emplace(
            cache_.stage(bytesKey(id), image, Cache::Tiers::StoreOnly, {.sha256 = id}));
    });
    staged.metaWritten = std::async(std::launch::async, [this, &staged, key = metaKey(id)] {
        staged.meta.emplace(cache_.stage(key, staged.record, Cache::Tiers::MemoryAndStore));
    });
}

void ProbeService::storeWithUpload(const std::string& id, const RequestParams& params,
                                   const std::vector<std::string_view>& parts,
                                   const std::string& key, Bytes result, StagedUpload& staged) {
    // A result can be computed again from its image: renamed with the batch before its fsync.
    StageOptions recomputable;
    recomputable.recomputable = true;
    Cache::Pending entry =
        cache_.stage(key, std::move(result), Cache::Tiers::MemoryAndStore, recomputable);
    const Remembered remembered = remember(id, params, parts, staged, &entry);
    staged.created = remembered.created;
    staged.stored = remembered.stored;
}

namespace {

// The mark of a record that the store refused, kept in memory only (a stored record never has
// it: it is added to the copy in memory after the store failed).
constexpr std::string_view kUnstoredMark = R"("unstored":true)";

std::string markedUnstored(const std::string& record) {
    return "{" + std::string(kUnstoredMark) + "," + record.substr(1);
}

}  // namespace

bool ProbeService::isStored(const std::string& id) {
    const Bytes record = cache_.get(metaKey(id));
    return record && record->find(kUnstoredMark) == std::string::npos;
}

ProbeService::Remembered ProbeService::remember(const std::string& id,
                                                const RequestParams& params,
                                                const std::vector<std::string_view>& parts,
                                                StagedUpload& staged, Cache::Pending* result) {
    std::lock_guard lock(storeMutex_);
    if (isStored(id)) {  // stored meanwhile: what was staged is dropped
        if (result) result->commit();
        return {false, true};
    }
    if (!staged.started) stageUpload(id, params, parts, staged);
    staged.wait();
    // Bytes first, the record last: a record on disk has its image behind it.
    std::vector<Cache::Pending*> batch{&*staged.bytes};
    if (result) batch.push_back(result);
    batch.push_back(&*staged.meta);
    const std::vector<bool> stored = cache_.commitAll(batch);
    if (stored.front() && stored.back()) return {true, true};
    // Not durable: nothing of it may be found in the store after a restart (a record without
    // its image, or an image nobody names), and this process keeps the record in memory,
    // marked, so that it serves the probe until then and a new upload tries the store again.
    cache_.store().erase(metaKey(id));
    cache_.store().erase(bytesKey(id));
    cache_.memory().put(metaKey(id), std::make_shared<const std::string>(markedUnstored(staged.record)));
    return {true, false};
}

ProbeReply ProbeService::document(const std::string& id, const RequestParams& params,
                                  const std::vector<std::string_view>* parts, Timings before,
                                  const UploadHooks* upload) {
    const std::string key = resultKey(id, params);
    const std::string& format = params.format;
    auto usable = [&](const Bytes& bundle) { return bundle && findInBundle(*bundle, format); };
    ProbeReply reply;
    reply.id = id;
    CacheTier tier = CacheTier::None;
    const auto lookupStart = std::chrono::steady_clock::now();
    Bytes bundle = cache_.get(key, &tier);
    before.storeMs = msSince(lookupStart);
    if (usable(bundle)) {
        reply.source = sourceOf(tier);
    } else {
        // A bundle that lacks this format: compute again.
        auto outcome = inflight_.run(key, [&]() -> Bytes {
            if (Bytes again = cache_.get(key); usable(again)) return again;  // finished meanwhile
            if (parts) return compute(id, params, *parts, before, upload);
            StoredProbe stored = loadProbe(id, true);
            return compute(id, params, splitParts(*stored.bytes, stored.partSizes), before, upload);
        });
        bundle = outcome.value;
        reply.source = outcome.leader ? ResultSource::Computed : ResultSource::Coalesced;
        if (!outcome.leader) metrics_.inc("probe_coalesced_requests_total");
    }
    metrics_.inc("probe_result_lookups_total", {{"source", std::string(sourceName(reply.source))}});
    auto view = findInBundle(*bundle, format);
    if (!view)
        throw Error(ErrorKind::Internal, "internal", "format " + format + " was not produced");
    reply.body = std::make_shared<const std::string>(view->body);
    reply.contentType = std::string(view->contentType);
    reply.etag = quotedEtag(view->body);
    return reply;
}

ComputeGate::Ticket ProbeService::enterGate() {
    auto ticket = gate_.enter();
    if (!ticket) {
        metrics_.inc("probe_rejected_total");
        throw ServiceError(ServiceErrorKind::Overloaded, "overloaded",
                           "too many computations are running or waiting; retry later");
    }
    return std::move(*ticket);
}

std::uint64_t ProbeService::decodedBytes(const RequestParams& params,
                                         const std::vector<std::string_view>& parts) const {
    // Decoded float RGB bytes of every part, from the headers (their 413/415 come from here).
    std::uint64_t bytes = 0;
    if (pixels_.limit()) {
        for (std::string_view p : parts) {
            const ImageHeader h = readHeader(asBytes(p), params.probe.decode);
            bytes += std::uint64_t(h.width) * std::uint64_t(h.height) * 3 * sizeof(float);
        }
    }
    return bytes;
}

Bytes ProbeService::compute(const std::string& id, const RequestParams& params,
                            const std::vector<std::string_view>& parts, const Timings& before,
                            const UploadHooks* upload) {
    const Deadline deadline(config_.deadlineMs, metrics_, "computation");
    auto ticket = enterGate();
    auto lease = pixels_.acquire(decodedBytes(params, parts));
    if (deadline.passed()) throw deadline.error("waited past");
    if (upload) upload->admitted();
    if (config_.computeDelayMs)
        std::this_thread::sleep_for(std::chrono::milliseconds(config_.computeDelayMs));
    const auto start = std::chrono::steady_clock::now();
    try {
        ProbeResult result;
        if (parts.size() == 6) {
            std::array<std::span<const std::uint8_t>, 6> faces;
            for (std::size_t i = 0; i < 6; ++i) faces[i] = asBytes(parts[i]);
            result = analyzeFaces(faces, params.probe);
        } else if (parts.size() == 1) {
            result = analyzeProbe(asBytes(parts[0]), params.probe);
        } else {
            throw Error(ErrorKind::Internal, "internal", "stored probe has no image parts");
        }
        result.timings.hashMs = before.hashMs;
        result.timings.storeMs = before.storeMs;
        // Every format at once: the exports are small next to the projection. The document is
        // rendered once, carrying its own time.
        std::vector<BundleEntry> entries;
        for (ExportFormat format : exportFormats()) {
            ExportBody out = format == ExportFormat::Json ? renderTimedDocument(result, id)
                                                          : renderExport(result, id, format);
            entries.push_back({std::string(exportFormatName(format)), out.contentType,
                               std::move(out.body)});
        }
        auto text = std::make_shared<const std::string>(encodeBundle(entries));
        metrics_.inc("probe_computations_total", {{"outcome", "ok"}});
        metrics_.observe("probe_decode_seconds", {}, result.timings.decodeMs / 1000.0);
        metrics_.observe("probe_projection_seconds", {}, result.timings.projectMs / 1000.0);
        metrics_.observe("probe_computation_seconds", {},
                         seconds(std::chrono::steady_clock::now() - start));
        // Too late: answered as a failure and not cached.
        if (deadline.passed()) throw deadline.error("ran past");
        if (upload)
            upload->store(resultKey(id, params), text);
        else
            cache_.put(resultKey(id, params), text);
        return text;
    } catch (const Error& e) {
        metrics_.inc("probe_computations_total", {{"outcome", kindLabel(e.kind())}});
        throw;
    } catch (const std::exception&) {
        metrics_.inc("probe_computations_total", {{"outcome", "internal"}});
        throw;
    }
}

ProbeReply ProbeService::preview(const std::string& id, const KeyValues& query) {
    if (!validId(id))
        throw ServiceError(ServiceErrorKind::BadRequest, "invalid_id",
                           "a probe id is 64 lower-case hex digits (the SHA-256 of the image)");
    StoredProbe stored = loadProbe(id, false);  // 404 before 503
    if (!renderer_)
        throw ServiceError(ServiceErrorKind::Unavailable, "renderer_unavailable",
                           "this server was built without the preview renderer");
    RequestParams params = parseRequest(query, stored.params, stored.partSizes.size() == 6);
    params.format = "json";
    // The preview parameters, parsed once for the key, the pixel budget and the render.
    const std::unique_ptr<const PreviewOptions> options = renderer_->parseOptions(query);
    const std::string key =
        "preview/" + id + "?" + canonicalParams(params) + "#" + options->canonical();
    ProbeReply reply;
    reply.id = id;
    CacheTier tier = CacheTier::None;
    Bytes png = cache_.get(key, &tier);
    if (png) {
        reply.source = sourceOf(tier);
    } else {
        ProbeReply doc = document(id, params, nullptr);
        auto outcome = inflight_.run(key, [&]() -> Bytes {
            if (Bytes again = cache_.get(key)) return again;
            // Like a computation: its deadline counts the queue and the pixel budget, and
            // it holds the bytes of what it decodes and renders until it is done.
            const Deadline deadline(config_.deadlineMs, metrics_, "preview");
            // The stored image is read only for a render that decodes it (background=1).
            const PreviewOptions::Footprint footprint = options->footprint();
            StoredProbe withBytes;
            std::vector<std::string_view> parts;
            if (footprint.decodesImage) {
                withBytes = loadProbe(id, true);
                parts = splitParts(*withBytes.bytes, withBytes.partSizes);
            }
            auto ticket = enterGate();
            std::uint64_t leased = 0;
            if (pixels_.limit()) {
                leased = footprint.bufferBytes;
                if (footprint.decodesImage) leased += decodedBytes(params, parts);
            }
            auto lease = pixels_.acquire(leased);
            if (deadline.passed()) throw deadline.error("waited past");
            // The document in the requested frame, typed again (its inverse, parseProbeDocument).
            const ParsedProbeDocument probe = parseProbeDocument(nlohmann::json::parse(*doc.body));
            const PreviewRequest request{id, probe.result, params, parts, *options};
            auto bytes = std::make_shared<const std::string>(renderer_->renderPng(request));
            if (deadline.passed()) throw deadline.error("ran past");  // not cached
            cache_.put(key, bytes);
            return bytes;
        });
        png = outcome.value;
        reply.source = outcome.leader ? ResultSource::Computed : ResultSource::Coalesced;
    }
    reply.body = png;
    reply.contentType = "image/png";
    reply.etag = quotedEtag(*png);
    return reply;
}

}  // namespace probe::server
