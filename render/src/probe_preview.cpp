#include "probe/render/probe_preview.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <span>

#include <glm/geometric.hpp>

#include "probe/error.h"
#include "probe/resample.h"
#include "range_check.h"

namespace probe::render {
namespace {

[[noreturn]] void badParameter(const std::string& key, const std::string& value, const std::string& allowed) {
    throw Error(ErrorKind::BadParameter, "bad_parameter",
                "bad value '" + value + "' for " + key + ": expected " + allowed);
}

template <typename T>
bool parseNumber(std::string_view text, T& out) {
    if (!text.empty() && text.front() == '+') text.remove_prefix(1);
    if (text.empty()) return false;
    auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
    return error == std::errc() && end == text.data() + text.size();
}

using detail::within;

// "x,y,z", or with `grey` also one number g for (g, g, g).
bool parseVector(std::string_view text, bool grey, glm::dvec3& out) {
    double parts[3] = {0.0, 0.0, 0.0};
    int count = 0;
    for (;;) {
        const std::size_t comma = text.find(',');
        if (count == 3 || !parseNumber(text.substr(0, comma), parts[count])) return false;
        ++count;
        if (comma == std::string_view::npos) break;
        text.remove_prefix(comma + 1);
    }
    if (count == 1 && grey) {
        out = glm::dvec3(parts[0]);
        return true;
    }
    out = glm::dvec3(parts[0], parts[1], parts[2]);
    return count == 3;
}

constexpr std::string_view kPreviewKeys[] = {"size",     "exposure", "tonemap",  "background", "light",
                                             "intensity", "specular", "hardness", "ambient",    "env_strength"};

void applyParameter(const std::string& key, const std::string& value, PreviewParams& p) {
    if (key == "size") {
        int size = 0;
        if (!parseNumber(value, size) || size < kMinPreviewSize || size > kMaxPreviewSize) {
            badParameter(key, value, "an integer in " + std::to_string(kMinPreviewSize) + ".." +
                                         std::to_string(kMaxPreviewSize));
        }
        p.size = size;
    } else if (key == "exposure") {
        double ev = 0.0;
        p.autoExposure = value == "auto";
        if (p.autoExposure) return;
        if (!parseNumber(value, ev) || !std::isfinite(ev) || std::abs(ev) > 64.0) {
            badParameter(key, value, "an EV number in -64..64, or auto");
        }
        p.exposureEv = ev;
    } else if (key == "tonemap") {
        std::optional<Tonemap> tonemap = parseTonemap(value);
        if (!tonemap) badParameter(key, value, "none or aces");
        p.tonemap = *tonemap;
    } else if (key == "background") {
        if (value != "0" && value != "1") badParameter(key, value, "0 or 1");
        p.background = value == "1";
    } else if (key == "light") {
        if (value == "off") {
            p.lighting.pointLight = false;
            return;
        }
        glm::dvec3 position;
        if (!parseVector(value, false, position) || !within(position, -kMaxLightDistance, kMaxLightDistance) ||
            glm::dot(position, position) <= 1.0) {
            badParameter(key, value, "x,y,z outside the unit sphere (|x,y,z| > 1), each in -1000..1000, or off");
        }
        p.lighting.pointLight = true;
        p.lighting.light.position = position;
    } else if (key == "intensity" || key == "specular" || key == "ambient") {
        glm::dvec3 colour;
        if (!parseVector(value, true, colour) || !within(colour, 0.0, kMaxLightValue)) {
            badParameter(key, value, "one number or r,g,b, each in 0..1e9");
        }
        (key == "intensity" ? p.lighting.light.intensity : key == "specular" ? p.lighting.light.specular
                                                                             : p.lighting.ambient) = colour;
    } else if (key == "hardness") {
        double hardness = 0.0;
        if (!parseNumber(value, hardness) || !within(hardness, kMinHardness, kMaxHardness)) {
            badParameter(key, value, "a Blinn exponent in 1..10000");
        }
        p.lighting.light.hardness = hardness;
    } else if (key == "env_strength") {
        double strength = 0.0;
        if (!parseNumber(value, strength) || !within(strength, 0.0, kMaxLightValue)) {
            badParameter(key, value, "a number in 0..1e9");
        }
        p.lighting.envStrength = strength;
    }
}

std::string shortest(double value) {
    value += 0.0;  // -0 reads "0"
    char buffer[64];
    auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
    return error == std::errc() ? std::string(buffer, end) : std::to_string(value);
}

std::string shortest(const glm::dvec3& v) { return shortest(v.x) + "," + shortest(v.y) + "," + shortest(v.z); }

glm::dmat4 columnMajor(const std::array<double, 16>& m) {
    glm::dmat4 out(0.0);
    for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) out[c][r] = m[std::size_t(c * 4 + r)];
    }
    return out;
}

std::span<const std::uint8_t> bytesOf(std::string_view part) {
    return {reinterpret_cast<const std::uint8_t*>(part.data()), part.size()};
}

// Empty while the lighting is off: a light-off key is the four plain parameters, whether the
// light keys were omitted or neutral, so both share one cached preview.
std::string canonicalLighting(const PreviewLighting& l) {
    if (!l.on()) return "";
    std::string out;
    if (l.pointLight) {
        out += "&light=" + shortest(l.light.position) + "&intensity=" + shortest(l.light.intensity) +
               "&specular=" + shortest(l.light.specular) + "&hardness=" + shortest(l.light.hardness);
    }
    return out + "&ambient=" + shortest(l.ambient) + "&env_strength=" + shortest(l.envStrength);
}

}  // namespace

bool isPreviewParamKey(std::string_view key) {
    return std::find(std::begin(kPreviewKeys), std::end(kPreviewKeys), key) != std::end(kPreviewKeys);
}

PreviewParams parsePreviewParams(const QueryPairs& query) {
    PreviewParams params;
    for (const auto& [key, value] : query) applyParameter(key, value, params);
    return params;
}

std::string canonicalPreviewParams(const PreviewParams& p) {
    return "size=" + std::to_string(p.size) + "&exposure=" + (p.autoExposure ? "auto" : shortest(p.exposureEv)) +
           "&tonemap=" + std::string(tonemapName(p.tonemap)) + "&background=" + (p.background ? "1" : "0") +
           canonicalLighting(p.lighting);
}

IrradianceMatrices matricesFromColumnMajor(const std::array<double, 16>& r, const std::array<double, 16>& g,
                                           const std::array<double, 16>& b) {
    return IrradianceMatrices{columnMajor(r), columnMajor(g), columnMajor(b)};
}

Image probeEnvironment(const std::vector<std::string_view>& parts, Layout layout, Frame frame,
                       const DecodeOptions& decode) {
    if (parts.size() == 6) {
        std::array<Image, 6> faces;
        std::array<const Image*, 6> pointers{};
        for (std::size_t i = 0; i < 6; ++i) {
            faces[i] = decodeImage(bytesOf(parts[i]), decode).image;
            pointers[i] = &faces[i];
        }
        return resampleToEquirect(assembleFaces(pointers), Layout::Faces, frame);
    }
    if (parts.size() != 1) {
        throw Error(ErrorKind::Internal, "bad_parts", "a probe is one image or six faces");
    }
    const Image image = decodeImage(bytesOf(parts[0]), decode).image;
    chooseLayout(layout, image.width, image.height);  // throws for a shape the layout refuses
    return resampleToEquirect(image, layout, frame);
}

std::string backgroundKey(std::string_view probeId, Layout layout, Frame frame, std::string_view decodeParams) {
    std::string key = std::string(probeId) + "/" + std::string(layoutName(layout)) + "/" + std::string(frameName(frame));
    if (!decodeParams.empty()) key.append("?").append(decodeParams);
    return key;
}

PreviewRequest makePreviewRequest(const IrradianceMatrices& matrices, double autoExposureEv,
                                  const PreviewParams& params, std::shared_ptr<const Image> environment,
                                  std::string key) {
    PreviewRequest request;
    request.matrices = matrices;
    request.size = params.size;
    request.exposureEv = params.autoExposure ? autoExposureEv : params.exposureEv;
    request.tonemap = params.tonemap;
    request.background = params.background;
    request.lighting = params.lighting;
    if (params.background) {
        request.backgroundEquirect = std::move(environment);
        request.backgroundKey = std::move(key);
    }
    return request;
}

PreviewRequest makePreviewRequest(const ProbeResult& probe, const PreviewParams& params,
                                  std::shared_ptr<const Image> environment, std::string key) {
    // The auto exposure was measured before any normalisation: take off what was applied.
    const double autoEv = probe.exposure.ev - std::log2(probe.normalizationScale);
    if (!probe.sun)
        return makePreviewRequest(probe.matrices, autoEv, params, std::move(environment),
                                  std::move(key));
    // sun=1: the residual and the sun (or the residual alone, which is the probe, without one).
    PreviewRequest request = makePreviewRequest(probe.sun->residualMatrices, autoEv, params,
                                                std::move(environment), std::move(key));
    if (probe.sun->sun)
        request.sun =
            PreviewRequest::SunLight{probe.sun->sun->direction, probe.sun->sun->irradiance};
    return request;
}

std::shared_ptr<const Image> EnvironmentCache::get(const std::string& key, const std::function<Image()>& make) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto found = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
        if (found != entries_.end()) {
            entries_.splice(entries_.begin(), entries_, found);
            return entries_.front().image;
        }
    }
    auto image = std::make_shared<const Image>(make());
    std::lock_guard<std::mutex> lock(mutex_);
    auto found = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.key == key; });
    if (found != entries_.end()) return found->image;  // another thread made it meanwhile
    entries_.push_front(Entry{key, image});
    if (entries_.size() > capacity_) entries_.pop_back();
    return image;
}

std::size_t EnvironmentCache::size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return entries_.size();
}

}  // namespace probe::render
