#include "probe/params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

#include "probe/error.h"
#include "probe/exports_format.h"
#include "probe/param_table.h"

namespace probe {

namespace {

std::string_view encodingName(RawFloat raw) {
    switch (raw) {
        case RawFloat::No: return "auto";
        case RawFloat::BigEndian: return "float-be";
        case RawFloat::LittleEndian: return "float-le";
    }
    return "auto";
}

std::vector<std::string_view> exportFormatNames() {
    std::vector<std::string_view> names;
    for (ExportFormat f : exportFormats()) names.push_back(exportFormatName(f));
    return names;
}

std::vector<ParamSpec> makeTable() {
    using V = std::string_view;
    return {
        {"layout", {"auto", "equirect", "angular", "mirrorball", "cross", "strip", "faces"}, 0, 0,
         false, "auto", "",
         "how the image maps to directions; auto picks by aspect ratio (faces: six multipart "
         "fields, or six files)",
         [](RequestParams& p, V v, double) {
             if (v == "auto") p.probe.layout.reset();
             else p.probe.layout = *parseLayout(v);
         }},
        {"order", {"1", "2"}, 0, 0, false, "2", "",
         "spherical-harmonic order (4 or 9 coefficients per channel)",
         [](RequestParams& p, V v, double) { p.probe.order = v[0] - '0'; }},
        {"frame", {"threejs", "paper"}, 0, 0, false, "threejs", "",
         "the frame of the coefficients: three.js's, or the paper's (x negated)",
         [](RequestParams& p, V v, double) { p.probe.frame = *parseFrame(v); }},
        {"nonfinite", {"reject", "zero"}, 0, 0, false, "reject", "",
         "NaN and infinite pixels: refused (422) or zeroed",
         [](RequestParams& p, V v, double) {
             p.probe.decode.nonfinite = v == "zero" ? NonFinitePolicy::Zero : NonFinitePolicy::Reject;
         }},
        {"negative", {"keep", "clamp"}, 0, 0, false, "keep", "",
         "negative pixels: kept (and counted) or clamped to 0",
         [](RequestParams& p, V v, double) {
             p.probe.decode.negative = v == "clamp" ? NegativePolicy::Clamp : NegativePolicy::Keep;
         }},
        {"encoding", {"auto", "float-be", "float-le"}, 0, 0, false, "auto", "",
         "Debevec's raw .float byte order; auto sniffs an image format",
         [](RequestParams& p, V v, double) {
             p.probe.decode.raw = v == "float-be"   ? RawFloat::BigEndian
                                  : v == "float-le" ? RawFloat::LittleEndian
                                                    : RawFloat::No;
         }},
        {"auto_exposure", {"mean", "p95", "max"}, 0, 0, false, "mean", "",
         "the statistic of E(n)/pi that the auto exposure maps to exposure_target",
         [](RequestParams& p, V v, double) {
             p.probe.exposureStatistic = *parseExposureStatistic(v);
         }},
        {"exposure_target", {}, 0, 1e6, true, "0.18", "a number in (0, 1e6], e.g. 0.18",
         "the value (> 0) that the auto exposure's statistic maps to",
         [](RequestParams& p, V, double t) { p.probe.exposureTarget = t; }},
        {"normalize", {"0", "1"}, 0, 0, false, "0", "",
         "1: coefficients scaled by 2^ev of the auto exposure",
         [](RequestParams& p, V v, double) { p.probe.normalize = v == "1"; }},
        {"window", {"none", "hann", "lanczos", "dering"}, 0, 0, false, "none", "",
         "per-band scaling against ringing (dering: the mildest window with E(n) >= 0)",
         [](RequestParams& p, V v, double) { p.probe.window = *parseWindow(v); }},
        {"tolerance", {}, 0, 0, false, "0", "0",
         "removed: any value but 0 (the old default, the full resolution) is refused",
         [](RequestParams&, V, double) {},
         "tolerance was removed: the full-resolution projection (the default) was faster and "
         "more accurate than every tolerance on every probe measured (docs/performance.md); "
         "leave it out (precision=double for more accuracy)"},
        {"rotate", {}, -360, 360, false, "0",
         "a finite number of degrees in [-360, 360], e.g. 90",
         "turn the environment by this many degrees about +Y of the frame (three.js "
         "makeRotationY): E_rot(n) = E(R^-1 n), exact on the coefficients",
         [](RequestParams& p, V, double degrees) {
             p.probe.rotateDegrees = degrees + 0.0;  // -0 reads as 0
         }},
        {"sun", {"0", "1"}, 0, 0, false, "0", "",
         "1: the dominant light as a directional light (`sun`) beside a residual SH of the rest "
         "(`residual`), in the document and the exports",
         [](RequestParams& p, V v, double) { p.probe.sun = v == "1"; }},
        {"precision", {"float", "double"}, 0, 0, false, "float", "",
         "the projection's sums: float lanes flushed to double per row (about 1e-7 of the "
         "largest coefficient), or double lanes throughout (about 1e-12; slower)",
         [](RequestParams& p, V v, double) { p.probe.precision = *parsePrecision(v); }},
        {"model", {"fixed", "auto"}, 0, 0, false, "fixed", "",
         "auto: the smallest of order 1, order 2 and order 2 + sun whose irradiance error (worst "
         "channel, over the sphere) is within max_error; its answer, with `model` saying the "
         "choice and each candidate's error (order and sun are then chosen, not given)",
         [](RequestParams& p, V v, double) { p.probe.autoModel = v == "auto"; }},
        {"max_error", {}, 0, 1, true, "0.05", "a relative irradiance error in (0, 1], e.g. 0.05",
         "with model=auto: the largest irradiance error allowed, relative to the mean "
         "irradiance",
         [](RequestParams& p, V, double e) { p.probe.maxError = e; }},
        {"format", exportFormatNames(), 0, 0, false, "json", "",
         "json: the probe document; otherwise that export (docs/exports.md)",
         [](RequestParams& p, V v, double) { p.format = std::string(v); }},
    };
}

std::string spelled(std::string_view key, const std::string& value, ParamSpelling spelling) {
    const std::string shown = value.substr(0, 64);
    if (spelling == ParamSpelling::Query) return "parameter " + std::string(key) + "=" + shown;
    std::string flag(key);
    std::replace(flag.begin(), flag.end(), '_', '-');
    return "option --" + flag + " " + shown;
}

std::string joined(const std::vector<std::string_view>& words) {
    std::string out;
    for (std::string_view w : words) {
        if (!out.empty()) out += '|';
        out += w;
    }
    return out;
}

// The number `value` spells, when it is one in the row's range.
std::optional<double> numberIn(const ParamSpec& spec, const std::string& value) {
    double x = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), x);
    if (ec != std::errc() || end != value.data() + value.size() || !std::isfinite(x))
        return std::nullopt;
    const bool aboveMin = spec.exclusiveMinimum ? x > spec.minimum : x >= spec.minimum;
    if (!aboveMin || x > spec.maximum) return std::nullopt;
    return x;
}

void apply(RequestParams& p, const ParamSpec& spec, const std::string& value,
           ParamSpelling spelling) {
    if (spec.isNumber()) {
        if (const std::optional<double> x = numberIn(spec, value)) return spec.set(p, value, *x);
    } else if (std::find(spec.values.begin(), spec.values.end(), value) != spec.values.end()) {
        return spec.set(p, value, 0);
    }
    if (!spec.removed.empty())
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    spelled(spec.key, value, spelling) + " is not taken: " +
                        std::string(spec.removed));
    const std::string allowed = spec.isNumber() ? std::string(spec.allowed) : joined(spec.values);
    throw Error(ErrorKind::BadParameter, "bad_parameter",
                spelled(spec.key, value, spelling) + " is not allowed; use " + allowed);
}

}  // namespace

const std::vector<ParamSpec>& paramTable() {
    static const std::vector<ParamSpec> table = makeTable();
    return table;
}

const ParamSpec* findParam(std::string_view key) {
    for (const ParamSpec& spec : paramTable())
        if (spec.key == key) return &spec;
    return nullptr;
}

namespace {

// Shortest text that reads back as the same double.
std::string formatNumber(double v) {
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, ec == std::errc() ? end : buf);
}

}  // namespace

bool isParamKey(std::string_view key) { return findParam(key) != nullptr; }

namespace {

// model=auto chooses order and sun: given beside it in the same query they are refused; given
// over a stored model=auto (the base) without `model`, they choose the model themselves
// (model=fixed). max_error means nothing without model=auto and is refused.
void checkModel(const KeyValues& kv, RequestParams& p, ParamSpelling spelling) {
    const auto given = [&](std::string_view key) {
        return std::any_of(kv.begin(), kv.end(), [&](const auto& e) { return e.first == key; });
    };
    for (const auto& [key, value] : kv) {
        if ((key == "order" || key == "sun") && p.probe.autoModel) {
            if (!given("model")) {
                p.probe.autoModel = false;
                continue;
            }
            throw Error(ErrorKind::BadParameter, "bad_parameter",
                        spelled(key, value, spelling) +
                            " is not allowed with model=auto, which chooses it; leave it out "
                            "or use " +
                            (spelling == ParamSpelling::Query ? "model=fixed" : "--model fixed"));
        }
    }
    for (const auto& [key, value] : kv)
        if (key == "max_error" && !p.probe.autoModel)
            throw Error(ErrorKind::BadParameter, "bad_parameter",
                        spelled(key, value, spelling) + " applies only with model=auto");
}

}  // namespace

RequestParams parseParams(const KeyValues& kv, RequestParams base, ParamSpelling spelling) {
    for (const auto& [key, value] : kv)
        if (const ParamSpec* spec = findParam(key)) apply(base, *spec, value, spelling);
    checkModel(kv, base, spelling);
    return base;
}

RequestParams parseStoredParams(const KeyValues& kv) {
    RequestParams p;
    for (const auto& [key, value] : kv)
        if (const ParamSpec* spec = findParam(key); spec && spec->removed.empty())
            apply(p, *spec, value, ParamSpelling::Query);
    return p;
}

KeyValues paramsToKeyValues(const RequestParams& p) {
    const ProbeOptions& o = p.probe;
    KeyValues kv = {
        {"layout", o.layout ? std::string(layoutName(*o.layout)) : "auto"},
        {"order", std::to_string(o.order)},
        {"frame", std::string(frameName(o.frame))},
        {"nonfinite", o.decode.nonfinite == NonFinitePolicy::Zero ? "zero" : "reject"},
        {"negative", o.decode.negative == NegativePolicy::Clamp ? "clamp" : "keep"},
        {"encoding", std::string(encodingName(o.decode.raw))},
        {"auto_exposure", std::string(exposureStatisticName(o.exposureStatistic))},
        {"exposure_target", formatNumber(o.exposureTarget)},
        {"normalize", o.normalize ? "1" : "0"},
        {"window", std::string(windowName(o.window))},
        // Removed; its old default stays in the keys, so that the answers cached before hold.
        {"tolerance", "0"},
        {"rotate", formatNumber(o.rotateDegrees)},
        {"sun", o.sun ? "1" : "0"},
        {"precision", std::string(precisionName(o.precision))},
    };
    if (!o.autoModel) return kv;
    // model=auto: its order and sun are chosen, not parameters.
    std::erase_if(kv, [](const auto& e) { return e.first == "order" || e.first == "sun"; });
    kv.emplace_back("model", "auto");
    kv.emplace_back("max_error", formatNumber(o.maxError));
    return kv;
}

namespace {

// Parameters added after the cache keys were first written: at their default they stay out of
// canonicalParams, so that the keys (and the answers cached under them) of requests that do
// not use them are what they were.
bool omittedAtDefault(const std::string& key, const std::string& value) {
    return ((key == "rotate" || key == "sun") && value == "0") ||
           (key == "precision" && value == "float");
}

}  // namespace

std::string canonicalParams(const RequestParams& p) {
    std::string s;
    for (const auto& [key, value] : paramsToKeyValues(p)) {
        if (omittedAtDefault(key, value)) continue;
        if (!s.empty()) s += '&';
        s += key + "=" + value;
    }
    return s;
}

}  // namespace probe
