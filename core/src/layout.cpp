// Texel geometry of every layout: direction (paper frame) and exact solid angle; and the
// inverse map. The conventions are written out in layout.h.
#include "probe/layout.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "probe/error.h"
#include "quadrature.h"

namespace probe {

using std::numbers::pi;

bool isCubeLayout(Layout layout) {
    return layout == Layout::Cross || layout == Layout::Strip || layout == Layout::Faces;
}

bool isDiscLayout(Layout layout) { return layout == Layout::Angular || layout == Layout::MirrorBall; }

std::string_view layoutName(Layout layout) {
    switch (layout) {
        case Layout::Equirect: return "equirect";
        case Layout::Angular: return "angular";
        case Layout::MirrorBall: return "mirrorball";
        case Layout::Cross: return "cross";
        case Layout::Strip: return "strip";
        case Layout::Faces: return "faces";
    }
    return "unknown";
}

std::optional<Layout> parseLayout(std::string_view name) {
    for (Layout l : {Layout::Equirect, Layout::Angular, Layout::MirrorBall, Layout::Cross,
                     Layout::Strip, Layout::Faces})
        if (layoutName(l) == name) return l;
    return std::nullopt;
}

// ---------------------------------------------------------------- shapes

static bool fitsLayout(Layout layout, int w, int h) {
    const long W = w, H = h;
    switch (layout) {
        case Layout::Equirect: return W == 2 * H;
        case Layout::Angular:
        case Layout::MirrorBall: return W == H;
        case Layout::Cross: return (3 * W == 4 * H && W % 4 == 0) || (4 * W == 3 * H && W % 3 == 0);
        case Layout::Strip:
        case Layout::Faces: return W == 6 * H || H == 6 * W;
    }
    return false;
}

static std::string shapeRule(Layout layout) {
    switch (layout) {
        case Layout::Equirect: return "2:1 (width = 2 x height)";
        case Layout::Angular:
        case Layout::MirrorBall: return "1:1 (square)";
        case Layout::Cross: return "4:3 or 3:4 with square faces";
        case Layout::Strip:
        case Layout::Faces: return "6:1 or 1:6";
    }
    return "";
}

LayoutChoice chooseLayout(std::optional<Layout> requested, int w, int h) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    if (w <= 0 || h <= 0) throw Error(ErrorKind::Unusable, "wrong_shape", "the image is empty");
    if (requested) {
        if (!fitsLayout(*requested, w, h))
            throw Error(ErrorKind::Unusable, "wrong_shape",
                        "a " + size + " image cannot be layout " + std::string(layoutName(*requested)) +
                            ", which needs " + shapeRule(*requested));
        return {*requested, false};
    }
    for (Layout l : {Layout::Equirect, Layout::Angular, Layout::Cross, Layout::Strip})
        if (fitsLayout(l, w, h)) return {l, true};
    throw Error(ErrorKind::Unusable, "wrong_shape",
                "cannot tell the layout of a " + size +
                    " image from its aspect ratio (2:1 equirect, 1:1 angular, 4:3 or 3:4 cross, "
                    "6:1 or 1:6 strip); pass layout=");
}

// ---------------------------------------------------------------- cube faces

glm::dvec3 cubeFaceDirection(CubeFace face, double s, double t) {
    switch (face) {
        case CubeFace::PX: return {1, -t, -s};
        case CubeFace::NX: return {-1, -t, s};
        case CubeFace::PY: return {s, 1, t};
        case CubeFace::NY: return {s, -1, -t};
        case CubeFace::PZ: return {s, -t, 1};
        case CubeFace::NZ: return {-s, -t, -1};
    }
    return {0, 0, 1};
}

// Solid angle of [0,s] x [0,t] on the face at distance 1: A(s, t) = atan2(st, sqrt(s^2+t^2+1)).
static double cubeCornerArea(double s, double t) {
    return std::atan2(s * t, std::sqrt(s * s + t * t + 1.0));
}

double cubeSolidAngle(double s0, double t0, double s1, double t1) {
    return cubeCornerArea(s0, t0) - cubeCornerArea(s0, t1) - cubeCornerArea(s1, t0) +
           cubeCornerArea(s1, t1);
}

struct FaceTexel {
    CubeFace face;
    int i, j;         // column and row inside the face, in the face table's orientation
    int faceSize;
};

// Which face texel a pixel of a cross or strip is; nullopt for the empty cells of a cross.
static std::optional<FaceTexel> faceTexel(Layout layout, int w, int h, int x, int y) {
    if (layout == Layout::Strip || layout == Layout::Faces) {
        const bool horizontal = w >= h;
        const int F = horizontal ? h : w;
        const int cell = horizontal ? x / F : y / F;
        return FaceTexel{kCubeFaces[cell], x % F, y % F, F};
    }
    const bool horizontal = w > h;
    const int F = horizontal ? w / 4 : w / 3;
    const int cx = x / F, cy = y / F, i = x % F, j = y % F;
    if (cy == 0 && cx == 1) return FaceTexel{CubeFace::PY, i, j, F};
    if (cy == 2 && cx == 1) return FaceTexel{CubeFace::NY, i, j, F};
    if (cy == 1) {
        if (cx == 0) return FaceTexel{CubeFace::NX, i, j, F};
        if (cx == 1) return FaceTexel{CubeFace::PZ, i, j, F};
        if (cx == 2) return FaceTexel{CubeFace::PX, i, j, F};
        if (cx == 3) return FaceTexel{CubeFace::NZ, i, j, F};
    }
    if (!horizontal && cy == 3 && cx == 1)  // -Z rotated by 180 degrees in the vertical cross
        return FaceTexel{CubeFace::NZ, F - 1 - i, F - 1 - j, F};
    return std::nullopt;
}

static TexelGeometry cubeTexel(const FaceTexel& f) {
    const double d = 2.0 / f.faceSize;
    const double s0 = -1.0 + f.i * d, t0 = -1.0 + f.j * d;
    const glm::dvec3 dir = cubeFaceDirection(f.face, s0 + 0.5 * d, t0 + 0.5 * d);
    return {glm::normalize(dir), cubeSolidAngle(s0, t0, s0 + d, t0 + d)};
}

// ---------------------------------------------------------------- discs (angular, mirror ball)

// Gauss-Legendre nodes and weights on [-1, 1], computed once.
struct GaussLegendre {
    static constexpr int n = 24;
    double x[n], w[n];
    GaussLegendre() { detail::gaussLegendre(n, x, w); }
};

static const GaussLegendre& gaussLegendre() {
    static const GaussLegendre g;
    return g;
}

// Flux of F = G(r)/r^2 (u, v) through the segment {normal coordinate c, tangential w in [a, b]}
// (outward normal along +c): integral of G(r)/r^2 c dw, r^2 = c^2 + w^2, only inside the disc.
static double edgeFlux(double c, double a, double b, double (*G)(double)) {
    if (c == 0.0 || std::abs(c) >= 1.0) return 0.0;
    const double half = std::sqrt(1.0 - c * c);
    a = std::max(a, -half);
    b = std::min(b, half);
    if (b <= a) return 0.0;
    const auto& gl = gaussLegendre();
    const double mid = 0.5 * (a + b), rad = 0.5 * (b - a);
    double sum = 0.0;
    for (int k = 0; k < GaussLegendre::n; ++k) {
        const double w = mid + rad * gl.x[k];
        const double r2 = c * c + w * w;
        sum += gl.w[k] * G(std::sqrt(r2)) / r2;
    }
    return c * rad * sum;
}

// Angle of the unit circle that lies inside the square.
static double arcInside(double u0, double v0, double u1, double v1) {
    std::vector<double> angles;
    auto add = [&](double u, double v) {
        double a = std::atan2(v, u);
        angles.push_back(a < 0 ? a + 2 * pi : a);
    };
    for (double c : {u0, u1}) {
        if (std::abs(c) >= 1.0) continue;
        const double h = std::sqrt(1.0 - c * c);
        if (h >= v0 && h <= v1) add(c, h);
        if (-h >= v0 && -h <= v1) add(c, -h);
    }
    for (double c : {v0, v1}) {
        if (std::abs(c) >= 1.0) continue;
        const double h = std::sqrt(1.0 - c * c);
        if (h >= u0 && h <= u1) add(h, c);
        if (-h >= u0 && -h <= u1) add(-h, c);
    }
    auto inside = [&](double a) {
        const double u = std::cos(a), v = std::sin(a);
        return u >= u0 && u <= u1 && v >= v0 && v <= v1;  // an arc tangent to an edge is inside
    };
    // No crossing: the whole circle is inside the square or none of it is.
    if (angles.empty()) return u0 <= -1.0 && u1 >= 1.0 && v0 <= -1.0 && v1 >= 1.0 ? 2 * pi : 0.0;
    std::sort(angles.begin(), angles.end());
    double total = 0.0;
    for (std::size_t k = 0; k < angles.size(); ++k) {
        const double a = angles[k];
        const double b = k + 1 < angles.size() ? angles[k + 1] : angles[0] + 2 * pi;
        if (b > a && inside(0.5 * (a + b))) total += b - a;
    }
    return total;
}

// Green's theorem: with div F = f for F = G(r)/r^2 (u, v), the solid angle of the square
// clipped to the disc is the flux through its straight edges inside the disc plus G(1) times
// the angle of the arc of the unit circle inside the square.
double texelSolidAngleDisc(double u0, double v0, double u1, double v1, double (*G)(double r)) {
    return edgeFlux(u1, v0, v1, G) - edgeFlux(u0, v0, v1, G) + edgeFlux(v1, u0, u1, G) -
           edgeFlux(v0, u0, u1, G) + G(1.0) * arcInside(u0, v0, u1, v1);
}

// Angular map: theta = pi r, dOmega = pi sin(pi r)/r du dv, G(r) = 1 - cos(pi r).
static double angularG(double r) { return 1.0 - std::cos(pi * r); }
// Mirror ball: dOmega = 4 du dv, G(r) = 2 r^2.
static double mirrorBallG(double r) { return 2.0 * r * r; }

// The direction seen at disc point (u, v) (r = |(u, v)| <= 1), or -Z outside the disc: a rim
// texel whose centre lies outside sees the rim's direction.
static glm::dvec3 discDirection(Layout layout, double u, double v) {
    const double r = std::sqrt(u * u + v * v);
    if (r > 1.0) return {0, 0, -1};
    if (layout == Layout::Angular) {
        const double theta = pi * r, s = r > 0 ? std::sin(theta) / r : 0.0;
        return glm::normalize(glm::dvec3(s * u, s * v, std::cos(theta)));
    }
    // Reflect the view ray (0,0,-1) about the normal (u, v, nz): (2 nz u, 2 nz v, 2 nz^2 - 1).
    const double nz = std::sqrt(std::max(0.0, 1.0 - r * r));
    return glm::normalize(glm::dvec3(2 * nz * u, 2 * nz * v, 2 * nz * nz - 1));
}

static glm::dvec3 discTexelDirection(Layout layout, int N, int x, int y) {
    const double half = 0.5 * N;
    const double u0 = (x - half) / half, u1 = (x + 1 - half) / half;
    const double v0 = (half - y - 1) / half, v1 = (half - y) / half;
    return discDirection(layout, 0.5 * (u0 + u1), 0.5 * (v0 + v1));
}

static TexelGeometry discTexel(Layout layout, int N, int x, int y) {
    const double half = 0.5 * N;
    const double u0 = (x - half) / half, u1 = (x + 1 - half) / half;
    const double v0 = (half - y - 1) / half, v1 = (half - y) / half;
    const bool isAngular = layout == Layout::Angular;
    const double omega = texelSolidAngleDisc(u0, v0, u1, v1, isAngular ? angularG : mirrorBallG);
    if (omega <= 0.0) return {};
    return {discTexelDirection(layout, N, x, y), omega};
}

// ---------------------------------------------------------------- equirect

static TexelGeometry equirectTexel(int w, int h, int x, int y) {
    const double phi = 2 * pi * (x + 0.5) / w - pi;
    const double theta0 = pi * y / h, theta1 = pi * (y + 1) / h;
    const double theta = 0.5 * (theta0 + theta1);
    // cos(theta0) - cos(theta1) = 2 sin((theta0+theta1)/2) sin((theta1-theta0)/2)
    const double omega = (2 * pi / w) * 2 * std::sin(theta) * std::sin(0.5 * (theta1 - theta0));
    const double st = std::sin(theta);
    // three.js: (cos phi sin theta, cos theta, sin phi sin theta); paper negates x.
    return {{-std::cos(phi) * st, std::cos(theta), std::sin(phi) * st}, omega};
}

TexelGeometry texelGeometry(Layout layout, int w, int h, int x, int y) {
    switch (layout) {
        case Layout::Equirect: return equirectTexel(w, h, x, y);
        case Layout::Angular:
        case Layout::MirrorBall: return discTexel(layout, w, x, y);
        case Layout::Cross:
        case Layout::Strip:
        case Layout::Faces: {
            const auto f = faceTexel(layout, w, h, x, y);
            return f ? cubeTexel(*f) : TexelGeometry{};
        }
    }
    return {};
}

glm::dvec3 texelDirection(Layout layout, int w, int h, int x, int y) {
    if (isDiscLayout(layout)) return discTexelDirection(layout, w, x, y);
    return texelGeometry(layout, w, h, x, y).direction;
}

int cubeFaceSize(Layout layout, int w, int h) {
    switch (layout) {
        case Layout::Strip:
        case Layout::Faces:
            return std::min(w, h);
        case Layout::Cross:
            return w > h ? w / 4 : w / 3;
        default:
            return 0;
    }
}

// ---------------------------------------------------------------- direction -> pixel

struct FaceCoords {
    CubeFace face;
    double s, t;
};

static FaceCoords cubeFaceOf(glm::dvec3 d) {
    const glm::dvec3 a = glm::abs(d);
    if (a.x >= a.y && a.x >= a.z)
        return d.x > 0 ? FaceCoords{CubeFace::PX, -d.z / a.x, -d.y / a.x}
                       : FaceCoords{CubeFace::NX, d.z / a.x, -d.y / a.x};
    if (a.y >= a.z)
        return d.y > 0 ? FaceCoords{CubeFace::PY, d.x / a.y, d.z / a.y}
                       : FaceCoords{CubeFace::NY, d.x / a.y, -d.z / a.y};
    return d.z > 0 ? FaceCoords{CubeFace::PZ, d.x / a.z, -d.y / a.z}
                   : FaceCoords{CubeFace::NZ, -d.x / a.z, -d.y / a.z};
}

static glm::dvec2 cubeLayoutPixel(Layout layout, int w, int h, glm::dvec3 d) {
    const FaceCoords f = cubeFaceOf(d);
    const int faceIndex = int(f.face);
    const bool horizontal = w >= h;
    if (layout == Layout::Strip || layout == Layout::Faces) {
        const int F = horizontal ? h : w;
        const double i = (f.s + 1) * 0.5 * F, j = (f.t + 1) * 0.5 * F;
        return horizontal ? glm::dvec2(faceIndex * F + i, j) : glm::dvec2(i, faceIndex * F + j);
    }
    const bool horizontalCross = w > h;
    const int F = horizontalCross ? w / 4 : w / 3;
    double i = (f.s + 1) * 0.5 * F, j = (f.t + 1) * 0.5 * F;
    int cx = 1, cy = 1;
    switch (f.face) {
        case CubeFace::PY: cy = 0; break;
        case CubeFace::NY: cy = 2; break;
        case CubeFace::NX: cx = 0; break;
        case CubeFace::PZ: break;
        case CubeFace::PX: cx = 2; break;
        case CubeFace::NZ:
            if (horizontalCross) {
                cx = 3;
            } else {
                cy = 3;
                i = F - i;
                j = F - j;
            }
            break;
    }
    return {cx * F + i, cy * F + j};
}

glm::dvec2 directionToPixel(Layout layout, int w, int h, glm::dvec3 d) {
    d = glm::normalize(d);
    switch (layout) {
        case Layout::Equirect: {
            const double phi = std::atan2(d.z, -d.x);  // three.js x = -paper x
            const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
            return {(phi + pi) / (2 * pi) * w, theta / pi * h};
        }
        case Layout::Angular: {
            const double r = std::acos(std::clamp(d.z, -1.0, 1.0)) / pi;
            const double rho = std::hypot(d.x, d.y);
            const double u = rho > 0 ? r * d.x / rho : r, v = rho > 0 ? r * d.y / rho : 0.0;  // -Z: a rim point
            return {(u + 1) * 0.5 * w, (1 - v) * 0.5 * h};
        }
        case Layout::MirrorBall: {
            // The ball's normal is the half vector of the camera direction +Z and d.
            glm::dvec3 n = d + glm::dvec3(0, 0, 1);
            const double len = glm::length(n);
            n = len > 1e-12 ? n / len : glm::dvec3(1, 0, 0);
            return {(n.x + 1) * 0.5 * w, (1 - n.y) * 0.5 * h};
        }
        case Layout::Cross:
        case Layout::Strip:
        case Layout::Faces: return cubeLayoutPixel(layout, w, h, d);
    }
    return {0, 0};
}

}  // namespace probe
