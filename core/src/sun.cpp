// Sun extraction (sun.h): detection, region, inpainting, the light, the residual, the errors.
#include "probe/sun.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <glm/geometric.hpp>
#include <memory>
#include <numbers>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "avx2.h"
#include "probe/error_model.h"
#include "probe/irradiance.h"
#include "quadrature.h"
#include "sun_pass.h"
#include "table_cache.h"

namespace probe {

namespace {

using std::numbers::pi;

const glm::dvec3 kLuminance(0.2126, 0.7152, 0.0722);  // Rec. 709

double luminance(glm::dvec3 c) { return glm::dot(c, kLuminance); }
double luminance(const float* t) { return detail::texelLuminance(t); }

// The probe's texels with their geometry computed once, on demand (exact disc solid angles
// are costly; only the texels near the sun need them).
class Texels {
  public:
    Texels(detail::TexelRows& rows, Layout layout, int width, int height)
        : rows_(rows), layout_(layout), width_(width), height_(height) {}

    int width() const { return width_; }
    int height() const { return height_; }
    std::int64_t index(int x, int y) const { return std::int64_t(y) * width_ + x; }
    int x(std::int64_t i) const { return int(i % width_); }
    int y(std::int64_t i) const { return int(i / width_); }

    glm::dvec3 radiance(std::int64_t i) const {
        const float* t = texel(i);
        return {t[0], t[1], t[2]};
    }
    double lum(std::int64_t i) const { return luminance(texel(i)); }

    const TexelGeometry& geometry(std::int64_t i) {
        auto it = cache_.find(i);
        if (it == cache_.end())
            it = cache_.emplace(i, texelGeometry(layout_, width_, height_, x(i), y(i))).first;
        return it->second;
    }

    // Whether the texel sees a direction (as the luminance scan counts texels: sun_pass.h).
    bool sees(int px, int py) {
        if (layout_ == Layout::Equirect || layout_ == Layout::Strip) return true;
        if (isDiscLayout(layout_)) return detail::insideDisc(width_, px, py);
        return geometry(index(px, py)).solidAngle > 0;  // cross: empty cells see nothing
    }

    // Texels touching i in the image (8-neighbourhood; equirect rows wrap), and for cube
    // layouts the texels seen about one texel away in direction (across face seams).
    std::vector<std::int64_t> neighbours(std::int64_t i) {
        std::vector<std::int64_t> out;
        const int px = x(i), py = y(i), w = width_, h = height_;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                if (!dx && !dy) continue;
                int nx = px + dx;
                const int ny = py + dy;
                if (ny < 0 || ny >= h) continue;
                if (layout_ == Layout::Equirect) nx = (nx + w) % w;
                if (nx < 0 || nx >= w) continue;
                if (sees(nx, ny)) out.push_back(index(nx, ny));
            }
        if (isCubeLayout(layout_)) acrossSeams(i, out);
        return out;
    }

  private:
    void acrossSeams(std::int64_t i, std::vector<std::int64_t>& out) {
        const TexelGeometry g = geometry(i);
        if (g.solidAngle <= 0) return;
        const glm::dvec3 d = g.direction;
        const glm::dvec3 a = std::abs(d.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 t1 = glm::normalize(glm::cross(d, a)), t2 = glm::cross(d, t1);
        const double step = 1.2 * std::sqrt(g.solidAngle);
        for (int k = 0; k < 8; ++k) {
            const double angle = k * pi / 4;
            const glm::dvec3 e = d + step * (std::cos(angle) * t1 + std::sin(angle) * t2);
            const glm::dvec2 p = directionToPixel(layout_, width_, height_, e);
            const int nx = std::clamp(int(std::floor(p.x)), 0, width_ - 1);
            const int ny = std::clamp(int(std::floor(p.y)), 0, height_ - 1);
            const std::int64_t j = index(nx, ny);
            if (j != i && sees(nx, ny) && std::find(out.begin(), out.end(), j) == out.end())
                out.push_back(j);
        }
    }

    const float* texel(std::int64_t i) const { return rows_.row(y(i)) + 3 * std::size_t(x(i)); }

    detail::TexelRows& rows_;
    Layout layout_;
    int width_, height_;
    std::unordered_map<std::int64_t, TexelGeometry> cache_;
};

double angleBetween(glm::dvec3 a, glm::dvec3 b) {
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Step 2: the texels >= threshold connected to the peak, or empty when they exceed the
// compactness limit.
std::vector<std::int64_t> thresholdRegion(Texels& t, std::int64_t peak, double threshold,
                                          double& solidAngle) {
    std::vector<std::int64_t> region{peak};
    std::unordered_set<std::int64_t> seen{peak};
    solidAngle = t.geometry(peak).solidAngle;
    for (std::size_t head = 0; head < region.size(); ++head)
        for (std::int64_t j : t.neighbours(region[head])) {
            if (!seen.insert(j).second || t.lum(j) < threshold) continue;
            region.push_back(j);
            solidAngle += t.geometry(j).solidAngle;
            if (solidAngle > kSunMaxSolidAngle) return {};
        }
    return region;
}

// The neighbours of a set that are not in it.
std::vector<std::int64_t> ringAround(Texels& t, const std::unordered_set<std::int64_t>& set) {
    std::vector<std::int64_t> ring;
    std::unordered_set<std::int64_t> seen;
    for (std::int64_t i : set)
        for (std::int64_t j : t.neighbours(i))
            if (!set.count(j) && seen.insert(j).second) ring.push_back(j);
    return ring;
}

struct Replaced {
    std::int64_t texel;
    glm::dvec3 direction;
    double solidAngle;
    glm::dvec3 delta;  // L - L_sky
};

// Step 3: Shepard interpolation of the ring outside the region into each region texel.
std::vector<Replaced> inpaint(Texels& t, const std::vector<std::int64_t>& region,
                              const std::vector<std::int64_t>& sources) {
    std::vector<Replaced> out;
    for (std::int64_t i : region) {
        const TexelGeometry g = t.geometry(i);
        glm::dvec3 sky(0.0);
        double weights = 0.0;
        for (std::int64_t j : sources) {
            const double a = std::max(angleBetween(g.direction, t.geometry(j).direction), 1e-9);
            const double w = 1.0 / (a * a);
            sky += w * t.radiance(j);
            weights += w;
        }
        if (weights > 0) sky /= weights;
        out.push_back({i, g.direction, g.solidAngle, t.radiance(i) - sky});
    }
    return out;
}

// Step 4: centroid and irradiance.
Sun lightOf(const std::vector<Replaced>& replaced) {
    Sun sun;
    glm::dvec3 centroid(0.0);
    for (const Replaced& r : replaced) {
        centroid += std::max(luminance(r.delta), 0.0) * r.solidAngle * r.direction;
        sun.solidAngle += r.solidAngle;
    }
    sun.direction =
        glm::length(centroid) > 0 ? glm::normalize(centroid) : replaced.front().direction;
    for (const Replaced& r : replaced)
        sun.irradiance +=
            r.delta * r.solidAngle * std::max(glm::dot(sun.direction, r.direction), 0.0);
    sun.irradiance = glm::max(sun.irradiance, glm::dvec3(0.0));  // a channel the sky outshines
    sun.texels = int(replaced.size());
    // A cap of solid angle 2 pi (1 - cos a).
    sun.angularRadiusDeg =
        std::acos(std::clamp(1.0 - sun.solidAngle / (2 * pi), -1.0, 1.0)) * 180.0 / pi;
    return sun;
}

// Step 5: L_lm - sum dL_i Y_lm(w_i) dOmega_i.
RadianceSH residualOf(const RadianceSH& full, const std::vector<Replaced>& replaced) {
    RadianceSH out = full;
    double Y[kMaxCoefficients];
    for (const Replaced& r : replaced) {
        shEvaluate(full.order, r.direction, Y);
        for (int k = 0; k < coefficientCount(full.order); ++k)
            out.L[k] -= r.delta * Y[k] * r.solidAngle;
    }
    return out;
}

ErrorStat errorStat(const std::vector<double>& model, const std::vector<double>& reference) {
    double mean = 0.0;
    for (double e : reference) mean += e;
    mean /= double(reference.size());
    const double scale = mean != 0.0 ? 1.0 / std::abs(mean) : 1.0;
    ErrorStat s;
    for (std::size_t i = 0; i < model.size(); ++i) {
        const double err = std::abs(model[i] - reference[i]) * scale;
        s.mean += err;
        s.max = std::max(s.max, err);
    }
    s.mean /= double(model.size());
    return s;
}

// The reference: brute force over the box-filtered copy, with the replaced texels' sun part
// moved from their coarse texel's direction to their own.
// The texel geometry of every texel of an image of this layout and size (row-major), made once
// per layout and size (the table cache, table_cache.h): the reference's coarse copy is of one
// size per probe size, and a disc texel's exact solid angle is costly.
struct ImageGeometry {
    std::vector<TexelGeometry> texels;
    std::size_t bytes() const { return texels.size() * sizeof(TexelGeometry); }
};

std::shared_ptr<const ImageGeometry> imageGeometry(Layout layout, int w, int h) {
    return detail::cachedTable<ImageGeometry>(
        {detail::kTexelGeometry + int(layout), w, h, 0, 0, 0}, [&] {
            auto g = std::make_shared<ImageGeometry>();
            g->texels.resize(std::size_t(w) * std::size_t(h));
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    g->texels[std::size_t(y) * w + x] = texelGeometry(layout, w, h, x, y);
            return g;
        });
}

// E[i] += lumOmega * max(n_i . d, 0) at every normal (glm::dot's sum, std::max's choice): the
// normals side by side, so that the loop runs in vector lanes with each sum as it was.
inline __attribute__((always_inline)) void addTermBody(glm::dvec3 d, double lumOmega,
                                                       const double* nx, const double* ny,
                                                       const double* nz, std::size_t count,
                                                       double* E) {
    for (std::size_t i = 0; i < count; ++i) {
        const double c = nx[i] * d.x + ny[i] * d.y + nz[i] * d.z;
        E[i] += lumOmega * (c < 0.0 ? 0.0 : c);
    }
}

#ifdef PROBE_HAVE_AVX2_KERNEL
__attribute__((target("avx2"))) void addTermAvx2(glm::dvec3 d, double lumOmega, const double* nx,
                                                 const double* ny, const double* nz,
                                                 std::size_t count, double* E) {
    addTermBody(d, lumOmega, nx, ny, nz, count, E);
}
#endif

void addTerm(glm::dvec3 d, double lumOmega, const double* nx, const double* ny, const double* nz,
             std::size_t count, double* E) {
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (detail::useAvx2()) return addTermAvx2(d, lumOmega, nx, ny, nz, count, E);
#endif
    addTermBody(d, lumOmega, nx, ny, nz, count, E);
}

std::vector<double> referenceIrradiance(const Image& coarse, Layout layout, int width,
                                        const std::vector<Replaced>& replaced,
                                        const std::vector<glm::dvec3>& normals) {
    const int k = width / coarse.width;
    struct Term {
        glm::dvec3 d;
        double lumOmega;
    };
    const std::shared_ptr<const ImageGeometry> kept =
        imageGeometry(layout, coarse.width, coarse.height);  // held: the cache may drop it
    const std::vector<TexelGeometry>& geometry = kept->texels;
    std::vector<Term> terms;
    for (int y = 0; y < coarse.height; ++y)
        for (int x = 0; x < coarse.width; ++x) {
            const TexelGeometry& g = geometry[std::size_t(y) * coarse.width + x];
            if (g.solidAngle > 0)
                terms.push_back({g.direction, luminance(coarse.texel(x, y)) * g.solidAngle});
        }
    for (const Replaced& r : replaced) {
        const int cx = int(r.texel % width) / k, cy = int(r.texel / width) / k;
        const double share = luminance(r.delta) * r.solidAngle;
        terms.push_back({geometry[std::size_t(cy) * coarse.width + cx].direction, -share});
        terms.push_back({r.direction, share});
    }
    std::vector<double> nx, ny, nz;
    for (const glm::dvec3& n : normals) nx.push_back(n.x), ny.push_back(n.y), nz.push_back(n.z);
    std::vector<double> E(normals.size(), 0.0);
    for (const Term& t : terms)
        addTerm(t.d, t.lumOmega, nx.data(), ny.data(), nz.data(), normals.size(), E.data());
    return E;
}

SunModelErrors modelErrors(const Image& coarse, Layout layout, int width, const RadianceSH& full,
                           const RadianceSH& residual, const Sun& sun,
                           const std::vector<Replaced>& replaced) {
    const std::vector<glm::dvec3> normals = detail::fibonacciSphere(64);
    const std::vector<double> reference =
        referenceIrradiance(coarse, layout, width, replaced, normals);
    std::vector<double> shOnly, model;
    for (const glm::dvec3& n : normals) {
        shOnly.push_back(luminance(evaluateIrradiance(full, n)));
        model.push_back(luminance(sunModelIrradiance(residual, sun.direction, sun.irradiance, n)));
    }
    return {errorStat(shOnly, reference), errorStat(model, reference), int(normals.size())};
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

}  // namespace

glm::dvec3 sunModelIrradiance(const RadianceSH& residual, glm::dvec3 direction,
                              glm::dvec3 irradiance, glm::dvec3 n) {
    return evaluateIrradiance(residual, n) + irradiance * std::max(glm::dot(n, direction), 0.0);
}

SunExtraction detail::extractSun(TexelRows& rows, Layout layout, int width, int height,
                                 const RadianceSH& full, const LuminanceScan& scan,
                                 const Image& coarse) {
    if (layout == Layout::Faces) layout = Layout::Strip;
    SunExtraction out;
    out.residual = full;
    Texels t(rows, layout, width, height);
    const struct {
        std::int64_t peak;
        double peakLum, medianLum;
    } s{scan.peak, scan.peakLuminance, scan.medianLuminance};
    out.peakLuminance = s.peakLum;
    out.medianLuminance = s.medianLum;
    if (s.peak < 0 || !(s.peakLum > 0)) {
        out.reason = "no_dominant_light: the probe has no bright texel";
        return out;
    }
    if (s.peakLum < kSunPeakOverMedian * s.medianLum) {
        out.reason = "no_dominant_light: peak luminance " + number(s.peakLum) + " is " +
                     number(s.peakLum / s.medianLum) + " times the median " + number(s.medianLum) +
                     "; a sun needs " + number(kSunPeakOverMedian);
        return out;
    }
    // The threshold doubles, up to half the peak, while the region is not compact: in a hazy
    // probe the glow around the sun stays above the first threshold over a wide area.
    out.threshold =
        std::max(kSunThresholdOfPeak * s.peakLum, kSunThresholdOverMedian * s.medianLum);
    double area = 0.0;
    std::vector<std::int64_t> core = thresholdRegion(t, s.peak, out.threshold, area);
    while (core.empty() && 2 * out.threshold <= 0.5 * s.peakLum) {
        out.threshold *= 2;
        core = thresholdRegion(t, s.peak, out.threshold, area);
    }
    if (core.empty()) {
        out.reason = "no_dominant_light: the texels above the threshold " + number(out.threshold) +
                     " around the peak cover more than " + number(kSunMaxSolidAngle) +
                     " sr (not compact)";
        return out;
    }
    std::unordered_set<std::int64_t> region(core.begin(), core.end());
    for (std::int64_t j : ringAround(t, region)) region.insert(j);  // the partly covered rim
    const std::vector<std::int64_t> sources = ringAround(t, region);
    std::vector<std::int64_t> regionList(region.begin(), region.end());
    std::sort(regionList.begin(), regionList.end());  // sums in a fixed order
    const std::vector<Replaced> replaced = inpaint(t, regionList, sources);
    const Sun sun = lightOf(replaced);
    const double share =
        luminance(sun.irradiance) / luminance(evaluateIrradiance(full, sun.direction));
    if (!(share >= kSunMinShare)) {
        out.reason = "no_dominant_light: the brightest compact light gives " + number(100 * share) +
                     "% of the irradiance toward it; a sun needs " + number(100 * kSunMinShare) +
                     "%";
        return out;
    }
    out.sun = sun;
    out.residual = residualOf(full, replaced);
    const auto texels = [](std::size_t n) {
        return std::to_string(n) + (n == 1 ? " texel" : " texels");
    };
    out.reason = "found: " + texels(core.size()) + " above the threshold " + number(out.threshold) +
                 ", " + std::to_string(sun.texels) + " replaced";
    out.errors = modelErrors(coarse, layout, width, full, out.residual, sun, replaced);
    return out;
}

SunExtraction extractSun(const Image& image, Layout layout, const RadianceSH& full) {
    const Layout shape = layout == Layout::Faces ? Layout::Strip : layout;
    const int w = image.width, h = image.height;
    detail::LuminanceScanner scanner(shape, w, h, h, 1);
    scanner.addBlock(0, h, image.rgb.data(), 0);
    detail::ImageRows rows(image);
    return detail::extractSun(rows, shape, w, h, full, scanner.finish(),
                              boxDownsample(image, shape, referenceFactor(shape, w, h)));
}

}  // namespace probe
