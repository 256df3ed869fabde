// Exposure normalisation: the exposure (EV) that maps a statistic of the reflected radiance
// E(n)/pi of a white Lambertian surface, over all normals of the sphere, to a target grey.
// Computed from the coefficients alone: no pixels are needed.
#pragma once

#include <optional>
#include <string_view>

#include "probe/coefficients.h"

namespace probe {

enum class ExposureStatistic { Mean, P95, Max };

std::string_view exposureStatisticName(ExposureStatistic s);  // "mean", "p95", "max"
std::optional<ExposureStatistic> parseExposureStatistic(std::string_view name);

constexpr double kMiddleGrey = 0.18;

struct AutoExposure {
    ExposureStatistic statistic = ExposureStatistic::Mean;
    double target = kMiddleGrey;  // the value the statistic maps to
    double value = 0.0;           // the statistic of the luminance of E(n)/pi
    double ev = 0.0;              // log2(target / value); 0 when value <= 0
    double scale = 1.0;           // 2^ev
};

// The mean is exact (the mean of E over the sphere is A_0 L00 Y00 = L00 sqrt(pi)/2, eq. 7-9);
// p95 and max are taken over a Fibonacci set of `samples` unit normals of equal area.
AutoExposure autoExposure(const RadianceSH& L, ExposureStatistic statistic,
                          double target = kMiddleGrey, int samples = 16384);

// L scaled by 2^ev (all coefficients, so E and the matrices scale likewise).
RadianceSH scaled(const RadianceSH& L, double scale);

}  // namespace probe
