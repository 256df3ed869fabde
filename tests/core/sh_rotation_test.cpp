// core/sh_rotation.h: the per-band rotation is exact, E_rot(n) = E(R^-1 n), with R three.js's
// makeRotationY; 360 degrees is the identity; the pipeline's `rotate` turns the whole result.
#include "probe/sh_rotation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <numbers>
#include <random>

#include "probe/error.h"
#include "probe/irradiance.h"
#include "probe/probe.h"
#include "reference.h"

namespace probe {
namespace {

using std::numbers::pi;

RadianceSH randomCoefficients(int order, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    RadianceSH L(order);
    for (auto& c : L.L) c = {u(rng), u(rng), u(rng)};
    L.L[0] += glm::dvec3(3.0);
    return L;
}

// three.js Matrix4.makeRotationY(theta), rows as in its source: [c 0 s; 0 1 0; -s 0 c].
glm::dmat3 threeMakeRotationY(double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    glm::dmat3 R(1.0);
    R[0][0] = c, R[1][0] = 0, R[2][0] = s;   // row 0 (glm: R[column][row])
    R[0][2] = -s, R[1][2] = 0, R[2][2] = c;  // row 2
    return R;
}

double maxRelative(const std::vector<glm::dvec3>& got, const std::vector<glm::dvec3>& want) {
    double diff = 0, ref = 0;
    for (std::size_t i = 0; i < got.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            diff = std::max(diff, std::abs(got[i][c] - want[i][c]));
            ref = std::max(ref, std::abs(want[i][c]));
        }
    return diff / ref;
}

TEST(ShRotation, RotationAboutYIsThreeJsMakeRotationY) {
    for (double deg : {-360.0, -271.5, -90.0, -33.0, 0.0, 12.5, 90.0, 180.0, 300.0, 360.0}) {
        const glm::dmat3 R = rotationAboutY(deg), T = threeMakeRotationY(deg * pi / 180);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) EXPECT_NEAR(R[i][j], T[i][j], 1e-15) << deg;
    }
    // +Z turns toward +X for +90 degrees (right-handed about +Y).
    const glm::dvec3 z = rotationAboutY(90) * glm::dvec3(0, 0, 1);
    EXPECT_EQ(z, glm::dvec3(1, 0, 0));
}

TEST(ShRotation, IrradianceOfTheRotatedCoefficientsIsTheIrradianceAtTheInverseRotatedNormal) {
    const auto normals = probe_test::randomDirections(200, 7);
    for (int order : {1, 2}) {
        const RadianceSH L = randomCoefficients(order, 11u + unsigned(order));
        for (double deg : {-360.0, -145.0, -90.0, -1e-3, 17.0, 90.0, 180.0, 233.3, 359.0}) {
            const glm::dmat3 R = rotationAboutY(deg);
            const RadianceSH Lr = rotated(L, R);
            std::vector<glm::dvec3> got, want, gotM;
            const IrradianceMatrices M = irradianceMatrices(Lr);
            for (const auto& n : normals) {
                got.push_back(evaluateIrradiance(Lr, n));                      // eq. 11
                gotM.push_back(evaluateIrradiance(M, n));                      // eq. 13
                want.push_back(evaluateIrradiance(L, glm::transpose(R) * n));  // R^-1 = R^T
            }
            EXPECT_LT(maxRelative(got, want), 1e-9) << "order " << order << " " << deg;
            EXPECT_LT(maxRelative(gotM, want), 1e-9) << "order " << order << " " << deg;
            // The radiance itself (not only the irradiance) turns: L_R(d) = L(R^-1 d).
            std::vector<glm::dvec3> radiance, radianceWant;
            for (const auto& d : normals) {
                radiance.push_back(evaluateRadiance(Lr, d));
                radianceWant.push_back(evaluateRadiance(L, glm::transpose(R) * d));
            }
            EXPECT_LT(maxRelative(radiance, radianceWant), 1e-9) << "order " << order << " " << deg;
        }
    }
}

TEST(ShRotation, KeepsTheEnergyOfEachBand) {
    const RadianceSH L = randomCoefficients(2, 5);
    const RadianceSH Lr = rotated(L, rotationAboutY(71));
    for (int l = 0; l <= 2; ++l) {
        glm::dvec3 e(0.0), er(0.0);
        for (int m = -l; m <= l; ++m) {
            e += L.L[shIndex(l, m)] * L.L[shIndex(l, m)];
            er += Lr.L[shIndex(l, m)] * Lr.L[shIndex(l, m)];
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(er[c], e[c], 1e-12 * e[c]) << l;
    }
}

TEST(ShRotation, FullTurnsAreExactlyTheIdentity) {
    const RadianceSH L = randomCoefficients(2, 3);
    for (double deg : {360.0, -360.0, 0.0}) {
        const RadianceSH Lr = rotated(L, rotationAboutY(deg));
        for (std::size_t k = 0; k < L.L.size(); ++k)
            EXPECT_EQ(Lr.L[k], L.L[k]) << deg << " k=" << k;
    }
    // and half turns are exact too: 180 = -180.
    const RadianceSH a = rotated(L, rotationAboutY(180)), b = rotated(L, rotationAboutY(-180));
    for (std::size_t k = 0; k < L.L.size(); ++k) EXPECT_EQ(a.L[k], b.L[k]);
}

TEST(ShRotation, RefusesOrdersAboveTwo) {
    EXPECT_THROW(rotated(RadianceSH(3), rotationAboutY(10)), Error);
}

// The pipeline: `rotate` turns the coefficients in the requested frame, and the peak texel
// direction with them; rotate=360 gives the result of rotate=0.
TEST(ShRotation, AnalyzeRotatesTheResultInEachFrame) {
    probe::Image image(64, 32);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x) {
            float* t = image.texel(x, y);
            t[0] = float(1 + 0.5 * x / 64.0);
            t[1] = float(0.5 + 0.02 * y);
            t[2] = float(0.3 + 0.01 * (x + y));
        }
    image.texel(40, 9)[0] = image.texel(40, 9)[1] = image.texel(40, 9)[2] = 500.0f;
    for (Frame frame : {Frame::ThreeJs, Frame::Paper}) {
        ProbeOptions o;
        o.layout = Layout::Equirect;
        o.frame = frame;
        const ProbeResult base = analyzeImage(image, o);
        o.rotateDegrees = 360;
        const ProbeResult full = analyzeImage(image, o);
        for (std::size_t k = 0; k < base.radiance.L.size(); ++k)
            EXPECT_EQ(full.radiance.L[k], base.radiance.L[k]);
        o.rotateDegrees = -120;
        const ProbeResult turned = analyzeImage(image, o);
        EXPECT_EQ(turned.rotateDegrees, -120);
        const glm::dmat3 R = rotationAboutY(-120);
        for (const auto& n : probe_test::randomDirections(50, 2)) {
            const glm::dvec3 a = evaluateIrradiance(turned.matrices, n);
            const glm::dvec3 b = evaluateIrradiance(base.matrices, glm::transpose(R) * n);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-9 * std::abs(b[c]));
        }
        EXPECT_LT(glm::length(turned.stats.peakDirection - R * base.stats.peakDirection), 1e-12);
    }
}

}  // namespace
}  // namespace probe
