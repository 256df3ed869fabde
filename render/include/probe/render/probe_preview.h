// From a probe to a preview request: what GET /v1/probes/{id}/preview.png and
// `probe-sh --preview out.png` both do.
//
//   probe::render::PreviewParams params{.size = 256, .exposureEv = 0, .tonemap = Tonemap::None,
//                                       .background = true};
//   auto environment = params.background
//       ? environments.get(backgroundKey(id, result.frame),
//                          [&] { return resampleToEquirect(decoded.image, result.layout.layout, result.frame); })
//       : nullptr;
//   RenderResult png = renderer.renderNow(makePreviewRequest(result, params, environment,
//                                                            backgroundKey(id, result.frame)));
#pragma once

#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "probe/frame.h"
#include "probe/image.h"
#include "probe/probe.h"
#include "probe/render/preview.h"

namespace probe::render {

struct PreviewParams {
    int size = 256;
    double exposureEv = 0.0;
    Tonemap tonemap = Tonemap::None;
    bool background = false;
};

// "<probe id>/<frame name>": the environment of one probe in one frame.
std::string backgroundKey(std::string_view probeId, Frame frame);

// The matrices of `probe` (already in its frame) with `params`; `environment` is required when
// params.background is set (else the render answers BadRequest).
PreviewRequest makePreviewRequest(const ProbeResult& probe, const PreviewParams& params,
                                  std::shared_ptr<const Image> environment = nullptr,
                                  std::string backgroundKey = {});

// Resampled environments (resampleToEquirect results, 256 x 128 RGB float, about 400 KB each)
// kept by key, least recently used dropped; thread-safe. Saves decoding and resampling the
// probe again for every background preview.
class EnvironmentCache {
public:
    explicit EnvironmentCache(std::size_t capacity = 16) : capacity_(capacity < 1 ? 1 : capacity) {}
    // The image under `key`, made by `make` on a miss (outside the lock; its exceptions pass
    // through and nothing is stored).
    std::shared_ptr<const Image> get(const std::string& key, const std::function<Image()>& make);
    std::size_t size() const;

private:
    struct Entry {
        std::string key;
        std::shared_ptr<const Image> image;
    };
    std::size_t capacity_;
    mutable std::mutex mutex_;
    std::list<Entry> entries_;  // most recently used first
};

}  // namespace probe::render
