// Box-filtered levels of a probe and the brute-force irradiance error model (error_model.h).
#include "probe/error_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "avx2.h"
#include "probe/error.h"
#include "probe/irradiance.h"
#include "projection_tables.h"
#include "row_solid_angles.h"
#include "quadrature.h"
#include "table_cache.h"
#include "probe/elapsed.h"

namespace probe {

using std::numbers::pi;

namespace {

const std::vector<glm::dvec3>& errorNormals() {
    static const std::vector<glm::dvec3> normals = detail::fibonacciSphere(64);
    return normals;
}

// The brute force's geometry of a copy of one layout and size: for each texel that sees a
// direction (row-major), max(0, n.d) at every normal, so that the sum over texels is a run of
// multiply-adds across the normals (in the texels' order: the same sums as texel by texel).
// Made once per layout and size (the table cache, table_cache.h).
struct CopyGeometry {
    std::vector<std::uint32_t> texels;  // y * width + x of the texels with a solid angle
    std::vector<double> facing;         // texels.size() x normals
    std::size_t bytes() const { return texels.size() * 4 + facing.size() * sizeof(double); }
};

std::shared_ptr<const CopyGeometry> makeCopyGeometry(Layout layout, int w, int h,
                                                     const std::vector<double>& weights) {
    auto g = std::make_shared<CopyGeometry>();
    const std::vector<glm::dvec3>& normals = errorNormals();
    const std::size_t seeing = std::size_t(std::count_if(weights.begin(), weights.end(),
                                                         [](double omega) { return omega > 0; }));
    g->texels.reserve(seeing);
    g->facing.reserve(seeing * normals.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!(weights[std::size_t(y) * w + x] > 0)) continue;
            g->texels.push_back(std::uint32_t(y * w + x));
            const glm::dvec3 d = texelDirection(layout, w, h, x, y);
            for (const glm::dvec3& n : normals) {
                const double c = n.x * d.x + n.y * d.y + n.z * d.z;
                g->facing.push_back(c > 0 ? c : 0.0);
            }
        }
    return g;
}

// bf[n] += lumOmega[k] * facing[k][n] for the texels k in order, four texels per pass over bf:
// the same sums in the same order as texel by texel, with a quarter of the loads and stores of
// bf. Each bf[n] is its own sum, so the vector width does not change them.
inline __attribute__((always_inline)) void bruteForceSums(const double* lumOmega,
                                                          const double* facing,
                                                          std::size_t texels, std::size_t N,
                                                          double* bf) {
    std::size_t k = 0;
    for (; k + 4 <= texels; k += 4) {
        const double a0 = lumOmega[k], a1 = lumOmega[k + 1], a2 = lumOmega[k + 2],
                     a3 = lumOmega[k + 3];
        const double *f0 = facing + k * N, *f1 = f0 + N, *f2 = f1 + N, *f3 = f2 + N;
        for (std::size_t n = 0; n < N; ++n)
            bf[n] = (((bf[n] + a0 * f0[n]) + a1 * f1[n]) + a2 * f2[n]) + a3 * f3[n];
    }
    for (; k < texels; ++k) {
        const double a = lumOmega[k], *f = facing + k * N;
        for (std::size_t n = 0; n < N; ++n) bf[n] += a * f[n];
    }
}

void bruteForceBaseline(const double* lumOmega, const double* facing, std::size_t texels,
                        std::size_t N, double* bf) {
    bruteForceSums(lumOmega, facing, texels, N, bf);
}

#ifdef PROBE_HAVE_AVX2_KERNEL
// AVX2 without FMA: four products and sums at once, each rounded as in the baseline.
__attribute__((target("avx2"))) void bruteForceAvx2(const double* lumOmega, const double* facing,
                                                    std::size_t texels, std::size_t N,
                                                    double* bf) {
    bruteForceSums(lumOmega, facing, texels, N, bf);
}
#endif

// The brute-force irradiance of the copy's luminance at every normal: sum over its texels of
// lumOmega * max(0, n.d).
std::vector<double> bruteForce(const CopyGeometry& g, const std::vector<double>& lumOmega,
                               std::size_t N) {
    std::vector<double> bf(N, 0.0);
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (detail::useAvx2()) {
        bruteForceAvx2(lumOmega.data(), g.facing.data(), lumOmega.size(), N, bf.data());
        return bf;
    }
#endif
    bruteForceBaseline(lumOmega.data(), g.facing.data(), lumOmega.size(), N, bf.data());
    return bf;
}

// Whether the geometry's texels are those with a solid angle in `weights`.
bool sameTexels(const CopyGeometry& g, const std::vector<double>& weights) {
    std::size_t seen = 0;
    for (std::size_t i = 0; i < weights.size(); ++i)
        if (weights[i] > 0 && (seen >= g.texels.size() || g.texels[seen++] != i)) return false;
    return seen == g.texels.size();
}

// The cached geometry of the copy (made anew, not kept, if the cached one's texels differ).
std::shared_ptr<const CopyGeometry> copyGeometry(Layout layout, int w, int h,
                                                 const std::vector<double>& weights) {
    std::shared_ptr<const CopyGeometry> g = detail::cachedTable<CopyGeometry>(
        {detail::kCopyGeometry + int(layout), w, h, 0, 0, 0},
        [&] { return makeCopyGeometry(layout, w, h, weights); });
    return sameTexels(*g, weights) ? g : makeCopyGeometry(layout, w, h, weights);
}

}  // namespace

bool canDownsample(Layout layout, int w, int h, int factor) {
    if (factor < 1 || w % factor != 0 || h % factor != 0) return false;
    if (isCubeLayout(layout)) return cubeFaceSize(layout, w, h) % factor == 0;
    return true;
}

// The factor for a reference copy of about `target` texels across (64 for equirect and discs,
// 24 per cube face): the largest common divisor of the sizes that keeps at least that many.
int referenceFactor(Layout layout, int w, int h) {
    const int across = isCubeLayout(layout) ? cubeFaceSize(layout, w, h) : w;
    const int target = isCubeLayout(layout) ? 24 : 64;
    const int g = std::gcd(w, h);
    int best = 1;
    for (int k = 1; k <= g; ++k)
        if (g % k == 0 && across / k >= target && canDownsample(layout, w, h, k)) best = k;
    return best;
}

namespace {

// The box filter, with the coarse texels' solid angles (the sums of their blocks').
Image downsample(const Image& image, Layout layout, int factor, std::vector<double>* weights) {
    BoxFilterStream stream(layout, image.width, image.height, factor);
    stream.addRows(0, image.height, image.rgb.data());
    return stream.finish(weights);
}

}  // namespace

struct BoxFilterStream::State {
    Layout layout;
    int w, h, factor, cw, ch, next = 0;
    detail::RowSolidAngles omegas;
    std::vector<double> sum, weight, omega;
    State(Layout l, int width, int height, int k)
        : layout(l),
          w(width),
          h(height),
          factor(k),
          cw(width / k),
          ch(height / k),
          omegas(l, width, height),
          sum(std::size_t(cw) * ch * 3, 0.0),
          weight(std::size_t(cw) * ch, 0.0),
          omega(width) {}
    void sumRows(int y0, int count, const float* rgb, double* omegaRow);
};

BoxFilterStream::BoxFilterStream(Layout layout, int w, int h, int factor) {
    if (layout == Layout::Faces) layout = Layout::Strip;
    if (!canDownsample(layout, w, h, factor))
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "cannot box-filter a " + std::to_string(w) + "x" + std::to_string(h) + " " +
                        std::string(layoutName(layout)) + " image by " + std::to_string(factor));
    state_ = std::make_unique<State>(layout, w, h, factor);
}
BoxFilterStream::~BoxFilterStream() = default;
BoxFilterStream::BoxFilterStream(BoxFilterStream&&) noexcept = default;

// Rows y0 .. y0 + count - 1 into the sums of their coarse rows; `omegaRow`: scratch of w doubles.
void BoxFilterStream::State::sumRows(int y0, int count, const float* rgb, double* omegaRow) {
    State& s = *this;
    const int k = s.factor;
    for (int y = y0; y < y0 + count; ++y) {
        s.omegas.row(y, omegaRow);
        const float* p = rgb + std::size_t(y - y0) * s.w * 3;
        const std::size_t base = std::size_t(y / k) * s.cw;
        const bool uniformRow = s.layout == Layout::Equirect;  // one solid angle per row
        for (int cx = 0; cx < s.cw; ++cx) {
            // Float partial sums over the block's k texels (two interleaved sets), then double.
            float r[2] = {0, 0}, g[2] = {0, 0}, b[2] = {0, 0};
            double o = 0;
            const int x0 = cx * k;
            if (uniformRow) {
                const float* q = p + 3 * x0;
                float r0 = 0, g0 = 0, b0 = 0, r1 = 0, g1 = 0, b1 = 0;
                int i = 0;
                for (; i + 2 <= k; i += 2, q += 6) {
                    r0 += q[0], g0 += q[1], b0 += q[2];
                    r1 += q[3], g1 += q[4], b1 += q[5];
                }
                if (i < k) r0 += q[0], g0 += q[1], b0 += q[2];
                r[0] = r0, r[1] = r1, g[0] = g0, g[1] = g1, b[0] = b0, b[1] = b1;
                const double wgt = omegaRow[x0];
                o = wgt * k;
                double* out = &s.sum[(base + cx) * 3];
                out[0] += (double(r[0]) + double(r[1])) * wgt;
                out[1] += (double(g[0]) + double(g[1])) * wgt;
                out[2] += (double(b[0]) + double(b[1])) * wgt;
            } else {
                for (int i = 0; i < k; ++i) {
                    const float* q = p + 3 * (x0 + i);
                    const float wgt = float(omegaRow[x0 + i]);
                    r[i & 1] += q[0] * wgt, g[i & 1] += q[1] * wgt, b[i & 1] += q[2] * wgt;
                    o += omegaRow[x0 + i];
                }
                double* out = &s.sum[(base + cx) * 3];
                out[0] += double(r[0]) + double(r[1]);
                out[1] += double(g[0]) + double(g[1]);
                out[2] += double(b[0]) + double(b[1]);
            }
            s.weight[base + cx] += o;
        }
    }
}

void BoxFilterStream::addRows(int y0, int count, const float* rgb) {
    State& s = *state_;
    if (y0 != s.next) throw Error(ErrorKind::Internal, "internal", "box filter rows out of order");
    s.sumRows(y0, count, rgb, s.omega.data());
    s.next = y0 + count;
}

void BoxFilterStream::addBlock(int y0, int count, const float* rgb) {
    State& s = *state_;
    if (y0 % s.factor != 0 || (count % s.factor != 0 && y0 + count != s.h) || y0 + count > s.h)
        throw Error(ErrorKind::Internal, "internal", "box filter block not on coarse rows");
    std::vector<double> omega(std::size_t(s.w));
    s.sumRows(y0, count, rgb, omega.data());
}

Image BoxFilterStream::finish(std::vector<double>* weights) {
    State& s = *state_;
    Image out(s.cw, s.ch);
    for (std::size_t i = 0; i < s.weight.size(); ++i)
        for (int c = 0; c < 3; ++c)
            out.rgb[i * 3 + c] = s.weight[i] > 0 ? float(s.sum[i * 3 + c] / s.weight[i]) : 0.0f;
    if (weights) *weights = s.weight;
    return out;
}

Image boxDownsample(const Image& image, Layout layout, int factor) {
    if (factor == 1 && canDownsample(layout, image.width, image.height, 1)) return image;
    return downsample(image, layout, factor, nullptr);
}

double relativeCoefficientError(const RadianceSH& a, const RadianceSH& b) {
    double err = 0.0, mag = 0.0;
    for (int k = 0; k < coefficientCount(b.order); ++k)
        for (int c = 0; c < 3; ++c) {
            const double av = k < int(a.L.size()) ? a.L[k][c] : 0.0;
            err = std::max(err, std::abs(av - b.L[k][c]));
            mag = std::max(mag, std::abs(b.L[k][c]));
        }
    return mag > 0 ? err / mag : err;
}

IrradianceErrorReport irradianceErrors(const Image& image, Layout layout) {
    const auto t0 = std::chrono::steady_clock::now();
    if (layout == Layout::Faces) layout = Layout::Strip;
    const int k = referenceFactor(layout, image.width, image.height);
    std::vector<double> weights;
    const Image coarse = downsample(image, layout, k, &weights);
    IrradianceErrorReport report = irradianceErrorsOfCopy(coarse, weights, layout);
    report.millis = msSince(t0);
    return report;
}

IrradianceErrorReport irradianceErrorsOfCopy(const Image& coarse,
                                             const std::vector<double>& weights, Layout layout) {
    const auto t0 = std::chrono::steady_clock::now();
    if (layout == Layout::Faces) layout = Layout::Strip;
    IrradianceErrorReport report;
    report.referenceWidth = coarse.width;
    report.referenceHeight = coarse.height;
    ProjectOptions options;
    options.order = kMaxOrder;
    options.threads = 1;
    const Projection p = project(coarse, layout, options);
    // Brute force over the copy's texels (directions and exact solid angles of its layout).
    const auto& normals = errorNormals();
    report.normals = int(normals.size());
    const std::shared_ptr<const CopyGeometry> g =
        copyGeometry(layout, coarse.width, coarse.height, weights);
    std::vector<double> lumOmega(g->texels.size());
    for (std::size_t k = 0; k < g->texels.size(); ++k) {
        const std::uint32_t i = g->texels[k];
        const float* L = coarse.rgb.data() + 3 * std::size_t(i);
        const double lum = 0.2126 * L[0] + 0.7152 * L[1] + 0.0722 * L[2];
        lumOmega[k] = lum * weights[i];
    }
    const std::vector<double> bf = bruteForce(*g, lumOmega, normals.size());
    double meanE = 0.0;
    for (double e : bf) meanE += e;
    meanE /= double(bf.size());
    const double scale = meanE != 0.0 ? 1.0 / std::abs(meanE) : 1.0;
    const glm::dvec3 lumW(0.2126, 0.7152, 0.0722);
    double Y[kMaxCoefficients];
    std::vector<std::array<double, kMaxOrder + 1>> sh(normals.size());
    for (std::size_t i = 0; i < normals.size(); ++i) {
        shEvaluate(kMaxOrder, normals[i], Y);
        double e = 0.0;
        for (int l = 0; l <= kMaxOrder; ++l) {
            for (int m = -l; m <= l; ++m) {
                const glm::dvec3& c = p.radiance.L[shIndex(l, m)];
                e +=
                    cosineLobe(l) * (c.x * lumW.x + c.y * lumW.y + c.z * lumW.z) * Y[shIndex(l, m)];
            }
            sh[i][l] = e;
        }
    }
    for (int o = 0; o <= kMaxOrder; ++o) {
        ErrorStat s;
        for (std::size_t i = 0; i < normals.size(); ++i) {
            const double err = std::abs(sh[i][o] - bf[i]) * scale;
            s.mean += err;
            s.max = std::max(s.max, err);
        }
        s.mean /= double(normals.size());
        report.byOrder[o] = s;
    }
    report.millis = msSince(t0);
    return report;
}

}  // namespace probe
