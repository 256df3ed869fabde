#include "probe/sh_rotation.h"

#include <cmath>
#include <glm/matrix.hpp>
#include <numbers>

#include "probe/error.h"

namespace probe {

namespace {

// The basis constants of the order-2 polynomials (sh.h): Y11 = k1 x, Y2-2 = kxy xy,
// Y20 = k20 (3z^2 - 1), Y22 = k22 (x^2 - y^2); Y2-1 = kxy yz and Y21 = kxy xz.
struct BandConstants {
    double k1, kxy, k20, k22;
};

BandConstants bandConstants() {
    return {shNormalization(1, 1), shNormalization(2, 2) * 6.0, shNormalization(2, 0) / 2.0,
            shNormalization(2, 2) * 3.0};
}

// sin and cos of `degrees` in [-180, 180), exact at multiples of 90.
void sinCosDegrees(double degrees, double& s, double& c) {
    if (degrees == 0.0 || degrees == 90.0 || degrees == -90.0 || degrees == -180.0) {
        s = degrees == 90.0 ? 1.0 : (degrees == -90.0 ? -1.0 : 0.0);
        c = degrees == 0.0 ? 1.0 : (degrees == -180.0 ? -1.0 : 0.0);
        return;
    }
    const double theta = degrees * std::numbers::pi / 180.0;
    s = std::sin(theta);
    c = std::cos(theta);
}

// Q of band 2 for one channel: d^T Q d = sum_m L_2m Y_2m(d) on the unit sphere.
glm::dmat3 bandTwoForm(const RadianceSH& L, int c, const BandConstants& k) {
    const double Lxy = L.L[shIndex(2, -2)][c], Lyz = L.L[shIndex(2, -1)][c];
    const double L20 = L.L[shIndex(2, 0)][c], Lxz = L.L[shIndex(2, 1)][c];
    const double L22 = L.L[shIndex(2, 2)][c];
    glm::dmat3 Q(0.0);  // symmetric: Q[i][j] = Q[j][i]
    Q[0][0] = -k.k20 * L20 + k.k22 * L22;
    Q[1][1] = -k.k20 * L20 - k.k22 * L22;
    Q[2][2] = 2.0 * k.k20 * L20;
    Q[0][1] = Q[1][0] = k.kxy * Lxy / 2.0;
    Q[1][2] = Q[2][1] = k.kxy * Lyz / 2.0;
    Q[0][2] = Q[2][0] = k.kxy * Lxz / 2.0;
    return Q;
}

// The inverse of bandTwoForm for a traceless symmetric Q.
void fromBandTwoForm(const glm::dmat3& Q, int c, const BandConstants& k, RadianceSH& L) {
    L.L[shIndex(2, -2)][c] = 2.0 * Q[0][1] / k.kxy;
    L.L[shIndex(2, -1)][c] = 2.0 * Q[1][2] / k.kxy;
    L.L[shIndex(2, 1)][c] = 2.0 * Q[0][2] / k.kxy;
    L.L[shIndex(2, 0)][c] = Q[2][2] / (2.0 * k.k20);
    L.L[shIndex(2, 2)][c] = (Q[0][0] - Q[1][1]) / (2.0 * k.k22);
}

}  // namespace

glm::dmat3 rotationAboutY(double degrees) {
    double reduced = std::fmod(degrees, 360.0);  // exact
    if (reduced >= 180.0) reduced -= 360.0;
    if (reduced < -180.0) reduced += 360.0;
    double s = 0.0, c = 1.0;
    sinCosDegrees(reduced, s, c);
    glm::dmat3 R(1.0);  // glm: R[column][row]
    R[0][0] = c;
    R[2][0] = s;
    R[0][2] = -s;
    R[2][2] = c;
    return R;
}

RadianceSH rotated(const RadianceSH& L, const glm::dmat3& R) {
    if (L.order > 2)
        throw Error(ErrorKind::Internal, "internal", "SH rotation is implemented for order <= 2");
    RadianceSH out = L;
    if (R == glm::dmat3(1.0)) return out;  // bit for bit: the band-2 round trip would round
    if (L.order >= 1) {
        // a = (L11, L1-1, L10) is the (x, y, z) vector of band 1: a' = R a.
        for (int c = 0; c < 3; ++c) {
            const glm::dvec3 a(L.L[shIndex(1, 1)][c], L.L[shIndex(1, -1)][c],
                               L.L[shIndex(1, 0)][c]);
            const glm::dvec3 b = R * a;
            out.L[shIndex(1, 1)][c] = b.x;
            out.L[shIndex(1, -1)][c] = b.y;
            out.L[shIndex(1, 0)][c] = b.z;
        }
    }
    if (L.order >= 2) {
        const BandConstants k = bandConstants();
        for (int c = 0; c < 3; ++c)
            fromBandTwoForm(R * bandTwoForm(L, c, k) * glm::transpose(R), c, k, out);
    }
    return out;
}

}  // namespace probe
