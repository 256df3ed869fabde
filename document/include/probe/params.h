// The request parameters shared by probe-sh (options) and probe-server (query string):
// parsed from key/value strings in one place, validated, and canonicalised for cache keys.
//   layout    auto|equirect|angular|mirrorball|cross|strip|faces   (default auto)
//   order     1|2                                                  (default 2)
//   frame     threejs|paper                                        (default threejs)
//   nonfinite reject|zero                                          (default reject)
//   negative  keep|clamp                                           (default keep)
//   encoding  auto|float-be|float-le  (Debevec's raw .float; auto = sniff an image format)
//   auto_exposure   mean|p95|max  statistic of E(n)/pi the auto exposure maps  (default mean)
//   exposure_target number > 0    the value it maps to                         (default 0.18)
//   normalize       0|1           scale the coefficients by the auto exposure  (default 0)
//   window    none|hann|lanczos|dering  per-band scaling against ringing (window.h) (default none)
//   tolerance removed: 0 (the old default) is taken and changes nothing, any other value is
//             refused (it was slower and less accurate than the default: docs/performance.md)
//   rotate    DEG in [-360, 360]  turn the environment about +Y of `frame` by three.js's
//             makeRotationY(DEG pi/180): E_rot(n) = E(R^-1 n), exact per band (sh_rotation.h)
//             (default 0)
//   sun       0|1  1: the dominant light as a directional light beside a residual SH (sun.h)
//             in the document and the exports                                   (default 0)
//   precision float|double  the projection's sums: float lanes flushed to double per row, or
//             double lanes throughout (projection.h)                            (default float)
//   model     fixed|auto  auto: the smallest of order 1, order 2, order 2 + sun whose irradiance
//             error is within max_error (model_choice.h); order and sun are then chosen:
//             refused beside model=auto, and over a base with model=auto (a stored probe)
//             they make it fixed again                                         (default fixed)
//   max_error E in (0, 1]  with model=auto only: the largest error allowed      (default 0.05)
//   format    json|threejs|unity|gltf|glsl|filament  (json: the probe document; exports_format.h)  (default
//   json)
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "probe/probe.h"

namespace probe {

struct RequestParams {
    ProbeOptions probe;
    std::string format = "json";
};

using KeyValues = std::vector<std::pair<std::string, std::string>>;

// How a refusal names what the user typed: a query parameter ("parameter rotate=400") or a
// probe-sh option ("option --rotate 400").
enum class ParamSpelling { Query, Flag };

// Applies each known key of `kv` over `base` (the table of param_table.h); unknown keys are
// ignored here (they may belong to another layer, e.g. preview `size`: the server refuses the
// keys a route does not take). Throws Error(BadParameter, "bad_parameter") with a message
// naming the key, the value and the allowed values.
RequestParams parseParams(const KeyValues& kv, RequestParams base = {},
                          ParamSpelling spelling = ParamSpelling::Query);

// A stored probe's parameters (paramsToKeyValues) read back: those of a removed parameter are
// dropped, not refused, so that a probe stored with one stays readable (answered without it).
// Throws as parseParams for a value no longer valid otherwise.
RequestParams parseStoredParams(const KeyValues& kv);

// Whether `key` is one of the parameters above (probe-sh turns them into options).
bool isParamKey(std::string_view key);

// The parameters that change the computed result, in a fixed order with every default
// spelled out, e.g.
// "layout=auto&order=2&frame=threejs&nonfinite=reject&negative=keep&encoding=auto", except the
// later ones (rotate, sun, precision) at their default, which are left out so that older keys
// hold; model=auto adds model and max_error and leaves out order and sun (it chooses them).
std::string canonicalParams(const RequestParams& params);

// The same parameters as key/value pairs (what a stored probe keeps).
KeyValues paramsToKeyValues(const RequestParams& params);

}  // namespace probe
