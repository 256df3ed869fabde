// The hook for GET /v1/probes/{id}/preview.png: the server asks a PreviewRenderer (the EGL
// renderer of render/, wired in by whoever links it) for the PNG and caches the bytes like any
// other result. Without one the route answers 503 renderer_unavailable and /healthz says
// "renderer": "not built". The query's preview parameters are parsed once, into the
// renderer's PreviewOptions; the probe comes typed (ProbeResult), never as JSON text.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "probe/params.h"
#include "probe/probe.h"

namespace probe::server {

// One request's preview parameters (size, exposure, tonemap, background, light), as the
// renderer parsed them.
class PreviewOptions {
  public:
    virtual ~PreviewOptions() = default;
    // In a fixed order with defaults spelled out (part of the cache key).
    virtual std::string canonical() const = 0;
    // What one render holds in memory, for the pixel budget (--pixel-budget-mb): its own
    // buffers (readback, PNG) in bytes, and whether it decodes the stored image (the service
    // adds that image's decoded size, estimated from the headers as for uploads).
    struct Footprint {
        std::uint64_t bufferBytes = 0;
        bool decodesImage = true;
    };
    virtual Footprint footprint() const = 0;
};

struct PreviewRequest {
    const std::string& id;        // the probe's id
    const ProbeResult& probe;     // its result in the requested frame
    const RequestParams& params;  // the probe's parameters (decode policies, ...)
    // The stored image, one file or six faces, where the options decode it (Footprint), else
    // empty.
    std::vector<std::string_view> imageParts;
    const PreviewOptions& options;  // parsed by parseOptions
};

class PreviewRenderer {
  public:
    virtual ~PreviewRenderer() = default;
    // Called once the server listens: a renderer slow to start (EGL) starts here, in the
    // background, so that the server answers before it is ready. Never blocks.
    virtual void start() {}
    // What /healthz reports under "renderer" (e.g. "ok", "starting", "unavailable: no EGL
    // display").
    virtual std::string status() const = 0;
    // The preview parameters of `query` (other keys ignored). Throws
    // probe::Error(BadParameter) for a bad value.
    virtual std::unique_ptr<const PreviewOptions> parseOptions(const KeyValues& query) const = 0;
    // PNG bytes; waits for a renderer still starting. Throws probe::Error (BadParameter, Internal) on failure, or ServiceError
    // (Unavailable: 503, Overloaded: 429) when the renderer cannot take the job.
    virtual std::string renderPng(const PreviewRequest& request) = 0;
};

}  // namespace probe::server
