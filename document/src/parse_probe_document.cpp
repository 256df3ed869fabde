#include "probe/parse_probe_document.h"

#include <cmath>
#include <cstdio>
#include <glm/gtc/type_ptr.hpp>
#include <optional>

#include "probe/error.h"
#include "probe/exposure.h"
#include "probe/frame.h"
#include "probe/layout.h"
#include "probe/window.h"

namespace probe {
namespace {

using nlohmann::json;

[[noreturn]] void notADocument(const std::string& what) {
    throw Error(ErrorKind::Internal, "internal", "not a probe document: " + what);
}

template <class T>
T named(const std::optional<T>& value, const json& name, const char* what) {
    if (!value) notADocument(std::string("unknown ") + what + " " + name.dump());
    return *value;
}

glm::dvec3 vec3(const json& a) {
    if (!a.is_array() || a.size() != 3) notADocument("a vector is not 3 numbers");
    return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
}

std::vector<glm::dvec3> coefficients(const json& a) {
    std::vector<glm::dvec3> out;
    for (const json& v : a) out.push_back(vec3(v));
    return out;
}

glm::dmat4 matrix(const json& a) {
    if (!a.is_array() || a.size() != 16) notADocument("a matrix is not 16 numbers");
    glm::dmat4 m(0.0);
    double* p = glm::value_ptr(m);  // column-major, as written
    for (int i = 0; i < 16; ++i) p[i] = a[std::size_t(i)].get<double>();
    return m;
}

IrradianceErrorReport errorModel(const json& e) {
    IrradianceErrorReport r;
    for (const json& o : e.at("by_order")) {
        const int order = o.at("order").get<int>();
        if (order < 0 || order > kMaxOrder) notADocument("irradiance_error order out of range");
        r.byOrder[std::size_t(order)] = {o.at("mean").get<double>(), o.at("max").get<double>()};
    }
    r.normals = e.at("normals").get<int>();
    const std::string reference = e.at("reference").get<std::string>();
    if (std::sscanf(reference.c_str(), "%dx%d", &r.referenceWidth, &r.referenceHeight) != 2)
        notADocument("irradiance_error.reference is not WxH");
    r.millis = e.at("ms").get<double>();
    return r;
}

ProbeStats stats(const json& s) {
    ProbeStats out;
    out.min = vec3(s.at("min"));
    out.max = vec3(s.at("max"));
    out.mean = vec3(s.at("mean"));
    out.counts.negative = s.at("negative_pixels").get<std::uint64_t>();
    out.counts.nonfinite = s.at("nonfinite_pixels").get<std::uint64_t>();
    out.dominantDirection = vec3(s.at("dominant_direction"));
    out.peakDirection = vec3(s.at("peak_direction"));
    out.peakLuminance = s.at("peak_luminance").get<double>();
    out.solidAngleSum = s.at("solid_angle_sum").get<double>();
    if (s.contains("irradiance_error")) out.irradianceError = errorModel(s["irradiance_error"]);
    const json& w = s.at("window");
    out.window = named(parseWindow(w.at("name").get<std::string>()), w.at("name"), "window");
    const json& factors = w.at("factors");
    if (factors.size() != out.windowFactors.size())
        notADocument("window.factors has the wrong length");
    for (std::size_t i = 0; i < factors.size(); ++i)
        out.windowFactors[i] = factors[i].get<double>();
    out.windowStrength = w.at("strength").get<double>();
    out.minIrradianceBefore = w.at("min_irradiance_before").get<double>();
    out.minIrradianceAfter = w.at("min_irradiance_after").get<double>();
    return out;
}

ErrorStat errorStat(const json& e) { return {e.at("mean").get<double>(), e.at("max").get<double>()}; }

// sun=1: `sun` (or null), `residual` and `stats.sun` (document.cpp's sunBlock, residualBlock,
// sunStats).
SunReport sunReport(const json& d, int order) {
    SunReport out;
    const json& s = d.at("stats").at("sun");
    out.reason = s.at("reason").get<std::string>();
    out.peakLuminance = s.at("peak_luminance").get<double>();
    out.medianLuminance = s.at("median_luminance").get<double>();
    out.threshold = s.at("threshold").get<double>();
    if (s.contains("errors")) {
        out.errors.shOnly = errorStat(s["errors"].at("sh_only"));
        out.errors.sunPlusResidual = errorStat(s["errors"].at("sun_plus_residual"));
        out.errors.normals = s["errors"].at("normals").get<int>();
    }
    const json& r = d.at("residual");
    out.residual.order = out.residualIrradiance.order = order;
    out.residual.L = coefficients(r.at("coefficients"));
    out.residualIrradiance.E = coefficients(r.at("irradiance"));
    const json& m = r.at("matrices");
    out.residualMatrices = {matrix(m.at("r")), matrix(m.at("g")), matrix(m.at("b"))};
    const json& sun = d.at("sun");
    if (!sun.is_null()) {
        Sun light;
        light.direction = vec3(sun.at("direction"));
        light.irradiance = vec3(sun.at("irradiance"));
        light.solidAngle = sun.at("solid_angle").get<double>();
        light.angularRadiusDeg = sun.at("angular_radius_deg").get<double>();
        light.texels = sun.at("texels").get<int>();
        out.sun = light;
    }
    return out;
}

}  // namespace

ParsedProbeDocument parseProbeDocument(const json& d) {
    try {
        ParsedProbeDocument out;
        ProbeResult& r = out.result;
        out.id = d.at("id").get<std::string>();
        r.layout.layout =
            named(parseLayout(d.at("layout").get<std::string>()), d.at("layout"), "layout");
        r.layout.guessed = d.at("layout_guessed").get<bool>();
        r.width = d.at("width").get<int>();
        r.height = d.at("height").get<int>();
        r.order = d.at("order").get<int>();
        r.frame = named(parseFrame(d.at("frame").get<std::string>()), d.at("frame"), "frame");
        r.radiance.order = r.irradiance.order = r.order;
        r.radiance.L = coefficients(d.at("coefficients"));
        r.irradiance.E = coefficients(d.at("irradiance"));
        const json& m = d.at("matrices");
        r.matrices = {matrix(m.at("r")), matrix(m.at("g")), matrix(m.at("b"))};
        r.stats = stats(d.at("stats"));
        const json& e = d.at("exposure");
        r.exposure.statistic = named(parseExposureStatistic(e.at("statistic").get<std::string>()),
                                     e.at("statistic"), "exposure statistic");
        r.exposure.target = e.at("target").get<double>();
        r.exposure.value = e.at("value").get<double>();
        r.exposure.ev = e.at("ev").get<double>();
        r.exposure.scale = std::exp2(r.exposure.ev);
        r.normalizationScale = e.at("normalization_scale").get<double>();
        if (d.contains("rotation")) r.rotateDegrees = d["rotation"].at("degrees").get<double>();
        if (d.contains("precision"))
            r.precision = named(parsePrecision(d["precision"].get<std::string>()), d["precision"],
                                "precision");
        if (d.contains("residual")) r.sun = sunReport(d, r.order);
        const json& t = d.at("timings_ms");
        r.timings = {t.at("decode").get<double>(), t.at("project").get<double>(),
                     t.at("derive").get<double>()};
        return out;
    } catch (const json::exception& e) {
        notADocument(e.what());
    }
}

}  // namespace probe
