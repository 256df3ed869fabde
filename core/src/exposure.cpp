#include "probe/exposure.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>

#include "probe/irradiance.h"
#include "quadrature.h"

namespace probe {

namespace {

const glm::dvec3 kLuminance(0.2126, 0.7152, 0.0722);  // Rec. 709


double reflectedLuminance(const RadianceSH& L, glm::dvec3 n) {
    return glm::dot(evaluateIrradiance(L, n), kLuminance) / std::numbers::pi;
}

}  // namespace

std::string_view exposureStatisticName(ExposureStatistic s) {
    switch (s) {
        case ExposureStatistic::Mean: return "mean";
        case ExposureStatistic::P95: return "p95";
        case ExposureStatistic::Max: return "max";
    }
    return "mean";
}

std::optional<ExposureStatistic> parseExposureStatistic(std::string_view name) {
    for (auto s : {ExposureStatistic::Mean, ExposureStatistic::P95, ExposureStatistic::Max})
        if (exposureStatisticName(s) == name) return s;
    return std::nullopt;
}

AutoExposure autoExposure(const RadianceSH& L, ExposureStatistic statistic, double target,
                          int samples) {
    AutoExposure a;
    a.statistic = statistic;
    a.target = target;
    if (statistic == ExposureStatistic::Mean) {
        // (1/4pi) integral of E/pi = A_0 L00 Y00 / pi = L00 Y00.
        a.value = glm::dot(L.L[0], kLuminance) * shNormalization(0, 0);
    } else {
        std::vector<double> values;
        for (const glm::dvec3& n : detail::fibonacciSphere(samples))
            values.push_back(reflectedLuminance(L, n));
        if (statistic == ExposureStatistic::Max) {
            a.value = *std::max_element(values.begin(), values.end());
        } else {
            const auto k = std::size_t(std::ceil(0.95 * samples)) - 1;
            std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
            a.value = values[k];
        }
    }
    if (a.value > 0 && std::isfinite(a.value)) {
        a.ev = std::log2(target / a.value);
        a.scale = std::exp2(a.ev);
    }
    return a;
}

RadianceSH scaled(const RadianceSH& L, double scale) {
    RadianceSH out = L;
    for (auto& c : out.L) c *= scale;
    return out;
}

}  // namespace probe
