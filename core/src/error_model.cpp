// Box-filtered levels of a probe and the brute-force irradiance error model (error_model.h).
#include "probe/error_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "avx2.h"
#include "probe/elapsed.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#include "probe/error.h"
#include "probe/irradiance.h"
#include "projection_tables.h"
#include "quadrature.h"
#include "row_solid_angles.h"
#include "table_cache.h"

namespace probe {

using std::numbers::pi;

namespace {

const std::vector<glm::dvec3>& errorNormals() {
    static const std::vector<glm::dvec3> normals = detail::fibonacciSphere(64);
    return normals;
}

// The normals side by side (x, y, z arrays), for loops across them.
struct NormalLanes {
    std::vector<double> x, y, z;
};

const NormalLanes& errorNormalLanes() {
    static const NormalLanes lanes = [] {
        NormalLanes l;
        for (const glm::dvec3& n : errorNormals())
            l.x.push_back(n.x), l.y.push_back(n.y), l.z.push_back(n.z);
        return l;
    }();
    return lanes;
}

// max(0, n.d) of a normal and a direction.
inline __attribute__((always_inline)) double facing(double nx, double ny, double nz, double dx,
                                                    double dy, double dz) {
    const double c = nx * dx + ny * dy + nz * dz;
    return c > 0 ? c : 0.0;
}

// The brute force's geometry of a copy of one layout and size (the table cache, table_cache.h):
// the texels that see a direction (row-major) and their directions. max(0, n.d) is computed
// where it is summed: a table of it (1 MiB at 64 x 32) saved ~10 us a request once made, and
// making it cost 3-5 ms of page faults, in every process.
struct CopyGeometry {
    std::vector<std::uint32_t> texels;  // y * width + x of the texels with a solid angle
    std::vector<double> x, y, z;        // their directions
    std::size_t bytes() const { return texels.size() * (4 + 3 * sizeof(double)); }
};

std::shared_ptr<const CopyGeometry> makeCopyGeometry(Layout layout, int w, int h,
                                                     const std::vector<double>& weights) {
    auto g = std::make_shared<CopyGeometry>();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!(weights[std::size_t(y) * w + x] > 0)) continue;
            g->texels.push_back(std::uint32_t(y * w + x));
            const glm::dvec3 d = texelDirection(layout, w, h, x, y);
            g->x.push_back(d.x), g->y.push_back(d.y), g->z.push_back(d.z);
        }
    return g;
}

// bf[n] += lumOmega[k] * max(0, n.d_k) for the texels k in order, four texels per pass over
// bf: the same sums in the same order as texel by texel, with a quarter of the loads and stores
// of bf. Each bf[n] is its own sum, so the vector width does not change them.
inline __attribute__((always_inline)) void bruteForceSums(const CopyGeometry& g,
                                                          const double* lumOmega, double* bf) {
    const NormalLanes& normals = errorNormalLanes();
    const std::size_t texels = g.texels.size(), N = normals.x.size();
    const double *nx = normals.x.data(), *ny = normals.y.data(), *nz = normals.z.data();
    const double *dx = g.x.data(), *dy = g.y.data(), *dz = g.z.data();
    std::size_t k = 0;
    for (; k + 4 <= texels; k += 4) {
        const double a0 = lumOmega[k], a1 = lumOmega[k + 1], a2 = lumOmega[k + 2],
                     a3 = lumOmega[k + 3];
        for (std::size_t n = 0; n < N; ++n) {
            const double f0 = facing(nx[n], ny[n], nz[n], dx[k], dy[k], dz[k]);
            const double f1 = facing(nx[n], ny[n], nz[n], dx[k + 1], dy[k + 1], dz[k + 1]);
            const double f2 = facing(nx[n], ny[n], nz[n], dx[k + 2], dy[k + 2], dz[k + 2]);
            const double f3 = facing(nx[n], ny[n], nz[n], dx[k + 3], dy[k + 3], dz[k + 3]);
            bf[n] = (((bf[n] + a0 * f0) + a1 * f1) + a2 * f2) + a3 * f3;
        }
    }
    for (; k < texels; ++k)
        for (std::size_t n = 0; n < N; ++n)
            bf[n] += lumOmega[k] * facing(nx[n], ny[n], nz[n], dx[k], dy[k], dz[k]);
}

void bruteForceBaseline(const CopyGeometry& g, const double* lumOmega, double* bf) {
    bruteForceSums(g, lumOmega, bf);
}

#ifdef PROBE_HAVE_AVX2_KERNEL
// AVX2 without FMA: four normals at once, each product and sum rounded as in the baseline.
__attribute__((target("avx2"))) void bruteForceAvx2(const CopyGeometry& g, const double* lumOmega,
                                                    double* bf) {
    bruteForceSums(g, lumOmega, bf);
}
#endif

// The brute-force irradiance of the copy's luminance at every normal: sum over its texels of
// lumOmega * max(0, n.d).
std::vector<double> bruteForce(const CopyGeometry& g, const std::vector<double>& lumOmega) {
    std::vector<double> bf(errorNormals().size(), 0.0);
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (detail::useAvx2()) {
        bruteForceAvx2(g, lumOmega.data(), bf.data());
        return bf;
    }
#endif
    bruteForceBaseline(g, lumOmega.data(), bf.data());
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
    std::shared_ptr<const CopyGeometry> g =
        detail::cachedTable<CopyGeometry>({detail::kCopyGeometry + int(layout), w, h, 0, 0, 0},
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

namespace {

// Over k texels (RGB floats at q, solid angles at omega): the float sums of L omega of the even
// texels into r[0], g[0], b[0] and of the odd ones into r[1], g[1], b[1], and the double sum of
// omega into o, each in the texels' order.
void weightedSums(const float* q, const double* omega, int k, float r[2], float g[2], float b[2],
                  double& o) {
    int i = 0;
#ifdef __SSE2__
    // A pair of texels at a time, the six sums side by side in vector lanes (r0 g0 b0 r1 | g1 b1):
    // each lane multiplies and adds as the scalar loop below does.
    __m128 first = _mm_setzero_ps(), second = _mm_setzero_ps();
    for (; i + 2 <= k; i += 2, q += 6) {
        const float w0 = float(omega[i]), w1 = float(omega[i + 1]);
        first = _mm_add_ps(first, _mm_mul_ps(_mm_loadu_ps(q), _mm_setr_ps(w0, w0, w0, w1)));
        const __m128 rest = _mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(q + 4));
        second = _mm_add_ps(second, _mm_mul_ps(rest, _mm_setr_ps(w1, w1, 0.0f, 0.0f)));
        o += omega[i];
        o += omega[i + 1];
    }
    float lanes[8];
    _mm_storeu_ps(lanes, first);
    _mm_storeu_ps(lanes + 4, second);
    r[0] += lanes[0], g[0] += lanes[1], b[0] += lanes[2];
    r[1] += lanes[3], g[1] += lanes[4], b[1] += lanes[5];
#endif
    for (; i < k; ++i, q += 3) {
        const float wgt = float(omega[i]);
        r[i & 1] += q[0] * wgt, g[i & 1] += q[1] * wgt, b[i & 1] += q[2] * wgt;
        o += omega[i];
    }
}

}  // namespace

// Rows y0 .. y0 + count - 1 into the sums of their coarse rows; `omegaRow`: scratch of w doubles
// (unused for an equirect image).
void BoxFilterStream::State::sumRows(int y0, int count, const float* rgb, double* omegaRow) {
    State& s = *this;
    const int k = s.factor;
    const bool uniformRow = s.layout == Layout::Equirect;  // one solid angle per row
    for (int y = y0; y < y0 + count; ++y) {
        const double rowOmega = uniformRow ? s.omegas.equirectRow(y) : 0.0;
        if (!uniformRow) s.omegas.row(y, omegaRow);
        const float* p = rgb + std::size_t(y - y0) * s.w * 3;
        const std::size_t base = std::size_t(y / k) * s.cw;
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
                const double wgt = rowOmega;
                o = wgt * k;
                double* out = &s.sum[(base + cx) * 3];
                out[0] += (double(r[0]) + double(r[1])) * wgt;
                out[1] += (double(g[0]) + double(g[1])) * wgt;
                out[2] += (double(b[0]) + double(b[1])) * wgt;
            } else {
                weightedSums(p + 3 * x0, omegaRow + x0, k, r, g, b, o);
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
    // Scratch for a row's solid angles (an equirect row has one, and needs none).
    std::vector<double> omega(s.layout == Layout::Equirect ? 0 : std::size_t(s.w));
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
    const std::vector<double> bf = bruteForce(*g, lumOmega);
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
