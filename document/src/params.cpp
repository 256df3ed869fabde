#include "probe/params.h"

#include <charconv>
#include <cmath>

#include "probe/error.h"
#include "probe/exports_format.h"

namespace probe {

namespace {

[[noreturn]] void badValue(const std::string& key, const std::string& value,
                           const std::string& allowed) {
    throw Error(ErrorKind::BadParameter, "bad_parameter",
                "parameter " + key + "=" + value.substr(0, 64) + " is not allowed; use " + allowed);
}

std::string_view encodingName(RawFloat raw) {
    switch (raw) {
        case RawFloat::No: return "auto";
        case RawFloat::BigEndian: return "float-be";
        case RawFloat::LittleEndian: return "float-le";
    }
    return "auto";
}

void apply(RequestParams& p, const std::string& key, const std::string& value) {
    ProbeOptions& o = p.probe;
    if (key == "layout") {
        if (value == "auto") {
            o.layout.reset();
        } else if (auto l = parseLayout(value)) {
            o.layout = *l;
        } else {
            badValue(key, value, "auto|equirect|angular|mirrorball|cross|strip|faces");
        }
    } else if (key == "order") {
        if (value == "1" || value == "2")
            o.order = value[0] - '0';
        else
            badValue(key, value, "1|2");
    } else if (key == "frame") {
        if (auto f = parseFrame(value))
            o.frame = *f;
        else
            badValue(key, value, "threejs|paper");
    } else if (key == "nonfinite") {
        if (value == "reject") o.decode.nonfinite = NonFinitePolicy::Reject;
        else if (value == "zero") o.decode.nonfinite = NonFinitePolicy::Zero;
        else badValue(key, value, "reject|zero");
    } else if (key == "negative") {
        if (value == "keep") o.decode.negative = NegativePolicy::Keep;
        else if (value == "clamp") o.decode.negative = NegativePolicy::Clamp;
        else badValue(key, value, "keep|clamp");
    } else if (key == "encoding") {
        if (value == "auto") o.decode.raw = RawFloat::No;
        else if (value == "float-be") o.decode.raw = RawFloat::BigEndian;
        else if (value == "float-le") o.decode.raw = RawFloat::LittleEndian;
        else badValue(key, value, "auto|float-be|float-le");
    } else if (key == "auto_exposure") {
        if (auto st = parseExposureStatistic(value))
            o.exposureStatistic = *st;
        else
            badValue(key, value, "mean|p95|max");
    } else if (key == "exposure_target") {
        double t = 0;
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), t);
        if (ec != std::errc() || end != value.data() + value.size() || !(t > 0 && t <= 1e6))
            badValue(key, value, "a number in (0, 1e6], e.g. 0.18");
        o.exposureTarget = t;
    } else if (key == "normalize") {
        if (value == "0" || value == "1")
            o.normalize = value == "1";
        else
            badValue(key, value, "0|1");
    } else if (key == "window") {
        if (auto w = parseWindow(value))
            o.window = *w;
        else
            badValue(key, value, "none|hann|lanczos|dering");
    } else if (key == "tolerance") {
        double t = 0;
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), t);
        if (ec != std::errc() || end != value.data() + value.size() || !(t >= 0 && t <= 1))
            badValue(key, value, "a relative coefficient error in [0, 1], e.g. 1e-3 (0: off)");
        o.tolerance = t;
    } else if (key == "rotate") {
        double degrees = 0;
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), degrees);
        if (ec != std::errc() || end != value.data() + value.size() || !std::isfinite(degrees) ||
            degrees < -360.0 || degrees > 360.0)
            badValue(key, value, "a finite number of degrees in [-360, 360], e.g. 90");
        o.rotateDegrees = degrees + 0.0;  // -0 reads as 0
    } else if (key == "sun") {
        if (value == "0" || value == "1")
            o.sun = value == "1";
        else
            badValue(key, value, "0|1");
    } else if (key == "format") {
        if (parseExportFormat(value))
            p.format = value;
        else
            badValue(key, value, kExportFormatNames);
    }
}

// Shortest text that reads back as the same double.
std::string formatNumber(double v) {
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, ec == std::errc() ? end : buf);
}

}  // namespace

bool isParamKey(std::string_view key) {
    for (const auto& [k, v] : paramsToKeyValues({}))
        if (k == key) return true;
    return key == "format";
}

RequestParams parseParams(const KeyValues& kv, RequestParams base) {
    for (const auto& [key, value] : kv) apply(base, key, value);
    return base;
}

KeyValues paramsToKeyValues(const RequestParams& p) {
    const ProbeOptions& o = p.probe;
    return {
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
        {"tolerance", formatNumber(o.tolerance)},
        {"rotate", formatNumber(o.rotateDegrees)},
        {"sun", o.sun ? "1" : "0"},
    };
}

namespace {

// Parameters added after the cache keys were first written: at their default they stay out of
// canonicalParams, so that the keys (and the answers cached under them) of requests that do
// not use them are what they were.
bool omittedAtDefault(const std::string& key, const std::string& value) {
    return (key == "rotate" || key == "sun") && value == "0";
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
