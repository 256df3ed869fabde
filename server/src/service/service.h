// The probe service without HTTP: uploads and lookups of probes, each result computed once
// (concurrent identical requests coalesce), cached by SHA-256 of the image bytes and the
// canonical parameters, and admitted through a bounded work queue. The routes only parse the
// request, call these, and serialise.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "probe/params.h"
#include "service/compute_gate.h"
#include "service/inflight.h"
#include "service/metrics.h"
#include "service/preview.h"
#include "storage/cache.h"

namespace probe::server {

// Failures of the service that are not the core's probe::Error.
enum class ServiceErrorKind {
    BadRequest,   // 400: malformed id, missing upload (HTTP: the code says which)
    NotFound,     // 404
    Overloaded,   // 429: the work queue is full
    Unavailable,  // 503: the renderer is not available
    Deadline,     // 504: a computation or preview did not finish within --deadline-s (not cached)
};

class ServiceError : public std::runtime_error {
  public:
    ServiceError(ServiceErrorKind kind, std::string code, const std::string& message)
        : std::runtime_error(message), kind_(kind), code_(std::move(code)) {}
    ServiceErrorKind kind() const { return kind_; }
    const std::string& code() const { return code_; }

  private:
    ServiceErrorKind kind_;
    std::string code_;
};

enum class ResultSource { Memory, Disk, Computed, Coalesced, Remote };  // Remote: "redis"
std::string_view sourceName(ResultSource source);

struct ProbeReply {
    std::string id;
    Bytes body;  // the response body (the probe document as JSON, or a PNG)
    std::string contentType;
    std::string etag;      // strong, quoted: "\"<sha256 of body>\""
    bool created = false;  // upload: the probe was not stored before
    // Upload: its image and record are durable in the store tier (a 201 promises this). False
    // when the store refused them: the answer still carries the document, held in memory only.
    bool stored = true;
    ResultSource source = ResultSource::Computed;
};

// The probe id of an upload when it is known already: the SHA-256 of one image's bytes, taken
// while they arrived (the transport hashes every body), and the milliseconds it took.
struct KnownId {
    std::string_view id;  // empty: not known, the service hashes the parts
    double hashMs = 0.0;
};

struct ServiceConfig {
    std::uint64_t maxPixels = std::uint64_t(16384) * 8192;
    std::size_t queue = 16;              // computations running or waiting
    std::size_t computeThreads = 1;      // computations at once
    unsigned computeDelayMs = 0;         // testing only
    std::uint64_t pixelBudgetBytes = 0;  // decoded float RGB bytes at once; 0: unbounded
    unsigned deadlineMs = 0;  // per computation or preview render, waits included; 0: none
};

// Bytes of decoded pixels in flight: a computation takes its share (from the image headers)
// before decoding and gives it back when done, and so does a preview render (the probe it
// decodes and the renderer's buffers, PreviewRenderer::footprint); one that does not fit
// waits (it already holds a place in the bounded queue, so waiters are bounded). One image
// larger than the whole budget runs alone.
class PixelBudget {
  public:
    explicit PixelBudget(std::uint64_t limit) : limit_(limit) {}
    class Lease {
      public:
        Lease(PixelBudget* budget, std::uint64_t bytes) : budget_(budget), bytes_(bytes) {}
        Lease(Lease&& o) noexcept : budget_(o.budget_), bytes_(o.bytes_) { o.budget_ = nullptr; }
        Lease(const Lease&) = delete;
        Lease& operator=(const Lease&) = delete;
        Lease& operator=(Lease&&) = delete;
        ~Lease() {
            if (budget_) budget_->release(bytes_);
        }

      private:
        PixelBudget* budget_;
        std::uint64_t bytes_;
    };
    Lease acquire(std::uint64_t bytes) {
        if (limit_ == 0) return Lease(nullptr, 0);
        std::unique_lock lock(mutex_);
        freed_.wait(lock, [&] { return used_ == 0 || used_ + bytes <= limit_; });
        used_ += bytes;
        if (used_ > peak_) peak_ = used_;
        return Lease(this, bytes);
    }
    std::uint64_t used() const {
        std::lock_guard lock(mutex_);
        return used_;
    }
    std::uint64_t peak() const {
        std::lock_guard lock(mutex_);
        return peak_;
    }
    std::uint64_t limit() const { return limit_; }

  private:
    void release(std::uint64_t bytes) {
        {
            std::lock_guard lock(mutex_);
            used_ -= bytes;
        }
        freed_.notify_all();
    }
    const std::uint64_t limit_;
    mutable std::mutex mutex_;
    std::condition_variable freed_;
    std::uint64_t used_ = 0, peak_ = 0;
};

class ProbeService {
  public:
    ProbeService(Cache& cache, Metrics& metrics, const ServiceConfig& config,
                 PreviewRenderer* renderer = nullptr);

    // One image file (parts.size() == 1) or six faces px nx py ny pz nz. Throws probe::Error
    // (400/413/415/422) or ServiceError. `known`: the id of the parts, if already taken.
    ProbeReply upload(const std::vector<std::string_view>& parts, const KeyValues& query,
                      const KnownId& known = {});
    // A stored probe with its upload parameters, overridden by `query`.
    ProbeReply get(const std::string& id, const KeyValues& query);
    // The preview PNG of a stored probe (ServiceError Unavailable without a renderer).
    ProbeReply preview(const std::string& id, const KeyValues& query);

    static bool validId(std::string_view id);  // 64 lower-case hex digits
    std::string rendererStatus() const;
    std::size_t pendingComputations() const { return gate_.pending(); }
    std::size_t runningComputations() const { return gate_.running(); }
    const PixelBudget& pixelBudget() const { return pixels_; }

  private:
    struct StoredProbe {
        RequestParams params;                // as uploaded
        Bytes bytes;                         // all parts concatenated
        std::vector<std::size_t> partSizes;  // 1 entry, or 6 for faces
    };
    // An upload's image and record, written ahead (Cache::stage) while its result is
    // computed, stored with the result in one commit.
    struct StagedUpload;
    // What an upload adds to a computation of its own: `admitted`, called once the computation
    // holds its place in the queue and in the pixel budget, before it decodes (an upload
    // answered 429 writes nothing); `store`, which stores the result (in place of Cache::put)
    // under its key.
    struct UploadHooks {
        std::function<void()> admitted;
        std::function<void(const std::string& key, Bytes result)> store;
    };
    RequestParams parseRequest(const KeyValues& query, RequestParams base, bool faces) const;
    StoredProbe loadProbe(const std::string& id, bool needBytes);
    // Starts writing the image and the record ahead (the image from where it was received),
    // each on a thread of its own.
    void stageUpload(const std::string& id, const RequestParams& params,
                     const std::vector<std::string_view>& parts, StagedUpload& staged);
    // Stages `result` and stores it with the image and the record (remember).
    void storeWithUpload(const std::string& id, const RequestParams& params,
                         const std::vector<std::string_view>& parts, const std::string& key,
                         Bytes result, StagedUpload& staged);
    // What storing an upload came to.
    struct Remembered {
        bool created = false;  // this upload stored the probe (it was not stored before)
        bool stored = true;    // the probe's image and record are durable in the store tier
    };
    // Stores the image, `result` when given, and the record, in one commit (Cache::commitAll),
    // in that order; the image and the record staged first if they were not. When the probe is
    // stored already, only `result`. When the store refuses the image or the record, neither
    // is left in it: the record is kept in memory marked unstored, so that this process still
    // serves the probe and a later upload of it tries the store again.
    Remembered remember(const std::string& id, const RequestParams& params,
                        const std::vector<std::string_view>& parts, StagedUpload& staged,
                        Cache::Pending* result = nullptr);
    // Whether the probe `id` is stored (its record found, and not one kept in memory only).
    bool isStored(const std::string& id);
    // `before`: the stages already spent on this request (hash), for timings_ms. `upload`:
    // the hooks of the upload whose computation this is (null for a stored probe).
    ProbeReply document(const std::string& id, const RequestParams& params,
                        const std::vector<std::string_view>* parts, Timings before = {},
                        const UploadHooks* upload = nullptr);
    Bytes compute(const std::string& id, const RequestParams& params,
                  const std::vector<std::string_view>& parts, const Timings& before,
                  const UploadHooks* upload);
    // A place in the bounded work queue (ServiceError Overloaded when it is full).
    ComputeGate::Ticket enterGate();
    // The decoded float RGB bytes of `parts`, from their headers (0 without a pixel budget).
    std::uint64_t decodedBytes(const RequestParams& params,
                               const std::vector<std::string_view>& parts) const;

    Cache& cache_;
    Metrics& metrics_;
    const ServiceConfig config_;
    PreviewRenderer* renderer_;
    ComputeGate gate_;
    PixelBudget pixels_;
    InFlight<Bytes> inflight_;
    std::mutex storeMutex_;
};

// Cache keys: a stored probe's record (its upload parameters and part sizes), its image
// bytes, and the result bundle of one parameter set.
std::string metaKey(const std::string& id);
std::string bytesKey(const std::string& id);
std::string resultKey(const std::string& id, const RequestParams& params);

// Strong entity tag of a body: its SHA-256 in quotes.
std::string quotedEtag(std::string_view body);

// Splits `bytes` into views of the given sizes (they must add up).
std::vector<std::string_view> splitParts(std::string_view bytes,
                                         const std::vector<std::size_t>& sizes);

}  // namespace probe::server
