// From a probe to a preview request: what GET /v1/probes/{id}/preview.png and
// `probe-sh --preview out.png` both do.
//
//   PreviewParams params = parsePreviewParams(query);   // size, exposure, tonemap, background
//   std::shared_ptr<const Image> environment;
//   if (params.background)
//       environment = environments.get(backgroundKey(id, layout, frame),
//                                      [&] { return probeEnvironment(parts, layout, frame); });
//   RenderResult png = renderer.renderNow(
//       makePreviewRequest(matrices, autoEv, params, environment, backgroundKey(id, layout, frame)));
//   if (!png.ok()) ... png.status (BadRequest 400, Unavailable 503, Overloaded 429, Failed 500)
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "probe/decode.h"
#include "probe/frame.h"
#include "probe/image.h"
#include "probe/layout.h"
#include "probe/probe.h"
#include "probe/render/preview.h"

namespace probe::render {

// The preview's query parameters (DESIGN.md): size=N&exposure=EV|auto (default auto)&tonemap=none|aces&background=0|1,
// and the lights (all off by default; preview.h, PreviewLighting):
//   light=x,y,z|off  intensity=I|r,g,b  specular=S|r,g,b  hardness=H  ambient=A|r,g,b  env_strength=S
struct PreviewParams {
    int size = 256;           // 1..2048 (kMaxPreviewSize)
    double exposureEv = 0.0;  // `exposure`: a finite number in -64..64, read when autoExposure is off
    Tonemap tonemap = Tonemap::None;
    bool background = false;
    bool autoExposure = true;  // `exposure=auto` (the default): the probe's auto exposure EV; an EV turns it off
    PreviewLighting lighting{}; // off unless light, ambient or env_strength say otherwise
};

using QueryPairs = std::vector<std::pair<std::string, std::string>>;  // = probe::KeyValues

// Reads size, exposure, tonemap, background and the light parameters from `query` (other keys
// ignored; a repeated key: the last one wins). Colours take one grey value or r,g,b; numbers are
// plain decimals (a leading + allowed). Throws probe::Error(BadParameter, "bad_parameter")
// naming the key, the value and what is allowed.
PreviewParams parsePreviewParams(const QueryPairs& query);
// Whether `key` is one of the parameters parsePreviewParams reads.
bool isPreviewParamKey(std::string_view key);
// "size=256&exposure=0&tonemap=none&background=0" with every default spelled out, in this
// order (a cache key); exposure in shortest round-trip form, or "auto". When the lighting is
// on (PreviewLighting::on), "&light=x,y,z&intensity=r,g,b&specular=r,g,b&hardness=H" (only with
// the point light on) then "&ambient=r,g,b&env_strength=S" follow; light-off keys are the
// four parameters alone, the same whether the light keys were omitted or neutral.
std::string canonicalPreviewParams(const PreviewParams& params);

// Matrices from the probe document's `matrices` (16 numbers each, column-major).
IrradianceMatrices matricesFromColumnMajor(const std::array<double, 16>& r, const std::array<double, 16>& g,
                                           const std::array<double, 16>& b);

// The environment of a stored probe for background=1: decodes `parts` (one image, or six faces
// px nx py ny pz nz, assembled as layout `faces`) and resamples it to 256 x 128 in `frame`.
// Throws probe::Error as decodeImage and assembleFaces do.
Image probeEnvironment(const std::vector<std::string_view>& parts, Layout layout, Frame frame,
                       const DecodeOptions& decode = {});

// "<probe id>/<layout>/<frame>[?<decodeParams>]": names the environment of one probe read in
// one layout, in one frame, decoded one way; everything that changes its pixels must be in it
// (pass the canonical nonfinite/negative/raw parameters as decodeParams when they can vary).
std::string backgroundKey(std::string_view probeId, Layout layout, Frame frame, std::string_view decodeParams = {});

// `matrices` in the requested frame with `params`; `autoExposureEv` (the EV that brings these
// matrices to the target grey) is used when params.autoExposure is set. `environment` is required when params.background is set (else
// the render answers BadRequest); it is dropped otherwise.
PreviewRequest makePreviewRequest(const IrradianceMatrices& matrices, double autoExposureEv,
                                  const PreviewParams& params,
                                  std::shared_ptr<const Image> environment = nullptr,
                                  std::string backgroundKey = {});
// The same from a ProbeResult: its matrices, and for exposure=auto its exposure.ev less the
// normalisation already applied (0 for normalize=1).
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
