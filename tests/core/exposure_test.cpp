// Exposure from the coefficients (exposure.h): the statistic of the luminance of the reflected
// radiance E(n)/pi of a white Lambertian surface over all normals, and the EV that maps it to
// the target. Checked on environments whose statistics are known in closed form.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "probe/exposure.h"
#include "probe/irradiance.h"
#include "reference.h"

namespace {

using probe::ExposureStatistic;
using probe_test::dvec3;
using probe_test::kFourPi;
using probe_test::kPi;

double luminance(dvec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// A constant environment of radiance c: L00 = 2 sqrt(pi) c, and E(n)/pi = c for every normal.
probe::RadianceSH constantEnvironment(dvec3 c) {
    probe::RadianceSH L(2);
    L.L[0] = 2.0 * std::sqrt(kPi) * c;
    return L;
}

TEST(ExposureNames, RoundTrip) {
    for (ExposureStatistic s : {ExposureStatistic::Mean, ExposureStatistic::P95, ExposureStatistic::Max})
        EXPECT_EQ(probe::parseExposureStatistic(probe::exposureStatisticName(s)), s);
    EXPECT_EQ(probe::exposureStatisticName(ExposureStatistic::P95), "p95");
    EXPECT_EQ(probe::parseExposureStatistic("median"), std::nullopt);
}

TEST(AutoExposure, WhiteFurnaceEveryStatisticIsTheRadiance) {
    const dvec3 c(1.0, 0.5, 0.25);
    for (ExposureStatistic s : {ExposureStatistic::Mean, ExposureStatistic::P95, ExposureStatistic::Max}) {
        const probe::AutoExposure e = probe::autoExposure(constantEnvironment(c), s);
        EXPECT_EQ(e.statistic, s);
        EXPECT_NEAR(e.value, luminance(c), 1e-9) << probe::exposureStatisticName(s);
        EXPECT_NEAR(e.ev, std::log2(probe::kMiddleGrey / luminance(c)), 1e-9);
        EXPECT_NEAR(e.scale, std::exp2(e.ev), 1e-12);
    }
    const probe::AutoExposure half = probe::autoExposure(constantEnvironment(dvec3(0.5)), ExposureStatistic::Mean, 0.25);
    EXPECT_NEAR(half.ev, -1.0, 1e-12);
    EXPECT_NEAR(half.scale, 0.5, 1e-12);
}

// L = a + b.n, a linear environment: E(n)/pi = L00 Y00 + (2/3) (L1 . Y1(n)) is a + (2/3) b.n
// up to the basis constants: a + |beta| cos(angle to beta). Over the sphere cos is uniform on
// [-1, 1] (Archimedes), so the mean is a, the 95th percentile a + 0.9 |beta|, the max
// a + |beta|. The Fibonacci set of 16384 normals resolves the max to ~1 - cos(0.03) and the
// percentile to ~1e-4 of |beta|.
TEST(AutoExposure, LinearEnvironmentHasClosedFormStatistics) {
    const dvec3 grey(1.0);
    const dvec3 b = dvec3(0.3, -0.2, 0.4);  // radiance gradient, the same in every channel
    probe::RadianceSH L(2);
    L.L[0] = 2.0 * std::sqrt(kPi) * grey;
    const double k1 = std::sqrt(kFourPi / 3.0);  // integral of x Y11
    L.L[3] = dvec3(k1 * b.x);
    L.L[1] = dvec3(k1 * b.y);
    L.L[2] = dvec3(k1 * b.z);
    // E(n)/pi = 1 + (A1/pi) b.n = 1 + (2/3) b.n.
    const double beta = 2.0 / 3.0 * std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
    EXPECT_NEAR(probe::autoExposure(L, ExposureStatistic::Mean).value, 1.0, 1e-12);
    EXPECT_NEAR(probe::autoExposure(L, ExposureStatistic::P95).value, 1.0 + 0.9 * beta, 2e-3 * beta);
    EXPECT_NEAR(probe::autoExposure(L, ExposureStatistic::Max).value, 1.0 + beta, 1e-3 * beta);
}

TEST(AutoExposure, BlackEnvironmentKeepsTheExposure) {
    const probe::AutoExposure e = probe::autoExposure(probe::RadianceSH(2), ExposureStatistic::Mean);
    EXPECT_EQ(e.ev, 0.0);
    EXPECT_EQ(e.scale, 1.0);
}

// Brute force: the statistics of E(n)/pi over a dense equal-angle grid of normals weighted by
// exact solid angles (1024 x 512 cells, a weighted quantile for p95), for coefficients with
// every band present, against autoExposure from the coefficients alone.
TEST(AutoExposure, MatchesABruteForceDenseSphereGrid) {
    probe::RadianceSH L(2);
    const double c[9][3] = {{1.8, 1.7, 2.2}, {0.65, 0.87, 1.43}, {0.78, 0.40, 0.19},
                            {1.25, 0.83, 0.66}, {0.49, 0.35, 0.29}, {0.33, 0.20, 0.10},
                            {0.13, 0.10, 0.05}, {0.98, 0.50, 0.29}, {0.93, 0.44, 0.08}};
    for (int k = 0; k < 9; ++k) L.L[k] = dvec3(c[k][0], c[k][1], c[k][2]);
    const int W = 1024, H = 512;
    std::vector<std::pair<double, double>> values;  // (luminance of E/pi, solid angle)
    double weighted = 0.0, total = 0.0, maxValue = -1e300;
    for (int y = 0; y < H; ++y) {
        const double t0 = kPi * y / H, t1 = kPi * (y + 1) / H, theta = 0.5 * (t0 + t1);
        const double omega = (2 * kPi / W) * (std::cos(t0) - std::cos(t1));
        for (int x = 0; x < W; ++x) {
            const double phi = 2 * kPi * (x + 0.5) / W;
            const dvec3 n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            const double v = luminance(probe::evaluateIrradiance(L, n)) / kPi;
            values.emplace_back(v, omega);
            weighted += v * omega;
            total += omega;
            maxValue = std::max(maxValue, v);
        }
    }
    std::sort(values.begin(), values.end());
    double below = 0.0, p95 = values.back().first;
    for (const auto& [v, w] : values) {
        below += w;
        if (below >= 0.95 * total) {
            p95 = v;
            break;
        }
    }
    const double mean = weighted / total;
    EXPECT_NEAR(probe::autoExposure(L, ExposureStatistic::Mean).value, mean, 1e-5 * mean);
    EXPECT_NEAR(probe::autoExposure(L, ExposureStatistic::P95).value, p95, 2e-3 * p95);
    EXPECT_NEAR(probe::autoExposure(L, ExposureStatistic::Max).value, maxValue, 1e-3 * maxValue);
    const probe::AutoExposure e = probe::autoExposure(L, ExposureStatistic::P95, 0.5);
    EXPECT_NEAR(std::exp2(e.ev) * e.value, 0.5, 1e-12);
}

TEST(Scaled, ScalesEveryCoefficient) {
    probe::RadianceSH L(4);
    for (std::size_t k = 0; k < L.L.size(); ++k) L.L[k] = dvec3(double(k), -0.5 * double(k), 1.0);
    const probe::RadianceSH s = probe::scaled(L, 0.25);
    ASSERT_EQ(s.order, 4);
    ASSERT_EQ(s.L.size(), L.L.size());
    for (std::size_t k = 0; k < L.L.size(); ++k) EXPECT_EQ(s.L[k], 0.25 * L.L[k]) << k;
}

}  // namespace
