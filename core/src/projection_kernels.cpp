// The kernels of eq. 1-2 over one equirect row or one quadrant segment: float lanes (4, or 8
// with AVX2 chosen at run time) and double lanes. The scheme is described in projection.h.
#include "projection_kernels.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "avx2.h"
#include "probe/sh.h"
#include "projection_lanes.h"
#include "projection_tables.h"

namespace probe::detail {

namespace {

// One equirect row: S[j * 3 + c] = sum_x L_c(x) mode_j(x) for the 2 Order + 1 Fourier modes.
// Columns x and W-1-x have phi and -phi: with E = L(x) + L(W-1-x) and O = L(x) - L(W-1-x),
// the cosine sums take E and the sine sums O, over half the row; N column pairs a step, the
// last few pairs (and the middle column of an odd width) in scalar float.
template <class Ln, int Order>
PROBE_INLINE void equirectRowBody(const float* px, int w, const float* modes, int stride, double* S,
                                  RowRange& range) {
    using V = typename Ln::V;
    constexpr int N = Ln::N;
    const int pairs = w / 2;
    V s0[3], sc[Order + 1][3], ss[Order + 1][3], lo[3], hi[3], lumMax, kr, kg, kb, zero;
    Ln::splat(0.0f, zero);
    for (int c = 0; c < 3; ++c) {
        s0[c] = zero;
        for (int m = 0; m <= Order; ++m) sc[m][c] = ss[m][c] = zero;
        Ln::splat(kInfF, lo[c]);
        Ln::splat(-kInfF, hi[c]);
    }
    Ln::splat(-kInfF, lumMax);
    Ln::splat(0.2126f, kr);
    Ln::splat(0.7152f, kg);
    Ln::splat(0.0722f, kb);
    int x0 = 0;
    for (; x0 + N <= pairs; x0 += N) {
        V a[3], b[3];
        Ln::texels(px + 3 * x0, false, a[0], a[1], a[2]);
        Ln::texels(px + 3 * (w - N - x0), true, b[0], b[1], b[2]);
        for (int c = 0; c < 3; ++c) {
            V t;
            Ln::vmin(a[c], b[c], t);
            Ln::vmin(lo[c], t, lo[c]);
            Ln::vmax(a[c], b[c], t);
            Ln::vmax(hi[c], t, hi[c]);
        }
        const V la = kr * a[0] + kg * a[1] + kb * a[2];
        const V lb = kr * b[0] + kg * b[1] + kb * b[2];
        V lm;
        Ln::vmax(la, lb, lm);
        Ln::vmax(lumMax, lm, lumMax);
        const V E[3] = {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
        const V O[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
        for (int c = 0; c < 3; ++c) s0[c] += E[c];
        for (int m = 1; m <= Order; ++m) {
            V cm, sm;
            Ln::load(modes + (2 * m - 2) * stride + x0, cm);
            Ln::load(modes + (2 * m - 1) * stride + x0, sm);
            for (int c = 0; c < 3; ++c) {
                sc[m][c] += E[c] * cm;
                ss[m][c] += O[c] * sm;
            }
        }
    }
    float lumTail = -kInfF, loTail[3] = {kInfF, kInfF, kInfF}, hiTail[3] = {-kInfF, -kInfF, -kInfF};
    float t0[3] = {0, 0, 0}, tc[Order + 1][3] = {}, ts[Order + 1][3] = {};
    auto texel = [&](const float* p) {
        for (int c = 0; c < 3; ++c)
            loTail[c] = std::min(loTail[c], p[c]), hiTail[c] = std::max(hiTail[c], p[c]);
        lumTail = std::max(lumTail, 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]);
    };
    for (int x = x0; x < pairs; ++x) {
        const float* pa = px + 3 * x;
        const float* pb = px + 3 * (w - 1 - x);
        texel(pa);
        texel(pb);
        for (int c = 0; c < 3; ++c) {
            const float E = pa[c] + pb[c], O = pa[c] - pb[c];
            t0[c] += E;
            for (int m = 1; m <= Order; ++m) {
                tc[m][c] += E * modes[(2 * m - 2) * stride + x];
                ts[m][c] += O * modes[(2 * m - 1) * stride + x];
            }
        }
    }
    if (w % 2 == 1) {  // phi = 0: cos 1, sin 0
        const float* p = px + 3 * pairs;
        texel(p);
        for (int c = 0; c < 3; ++c) {
            t0[c] += p[c];
            for (int m = 1; m <= Order; ++m) tc[m][c] += p[c];
        }
    }
    auto hsum = [](const V& v) {
        double s = 0.0;
        for (int i = 0; i < N; i += 2) s += double(Ln::lane(v, i)) + double(Ln::lane(v, i + 1));
        return s;
    };
    auto hmin = [](const V& v, float x) {
        for (int i = 0; i < N; ++i) x = std::min(x, Ln::lane(v, i));
        return x;
    };
    auto hmax = [](const V& v, float x) {
        for (int i = 0; i < N; ++i) x = std::max(x, Ln::lane(v, i));
        return x;
    };
    for (int c = 0; c < 3; ++c) {
        S[c] = hsum(s0[c]) + double(t0[c]);
        for (int m = 1; m <= Order; ++m) {
            S[(2 * m - 1) * 3 + c] = hsum(sc[m][c]) + double(tc[m][c]);
            S[(2 * m) * 3 + c] = hsum(ss[m][c]) + double(ts[m][c]);
        }
        range.lo[c] = hmin(lo[c], loTail[c]);
        range.hi[c] = hmax(hi[c], hiTail[c]);
    }
    range.lumMax = hmax(lumMax, lumTail);
}

template <int Order>
void equirectRowFloat(const float* px, int w, const float* modes, int stride, double* S,
                      RowRange& range) {
    equirectRowBody<Lanes4, Order>(px, w, modes, stride, S, range);
}

#ifdef PROBE_HAVE_AVX2_KERNEL
template <int Order>
__attribute__((target("avx2"))) void equirectRowAvx2(const float* px, int w, const float* modes,
                                                     int stride, double* S, RowRange& range) {
    equirectRowBody<Lanes8, Order>(px, w, modes, stride, S, range);
}
#endif

// The same in double lanes (SumPrecision::Double, and rows whose float sums overflow).
template <int Order>
void equirectRowDouble(const float* px, int w, const double* modes, double* S, RowRange& range) {
    constexpr int J = modeCount(Order), V = 6;
    const std::size_t n = std::size_t(3) * w;
    double acc[J][V] = {};
    float lo[3] = {kInfF, kInfF, kInfF}, hi[3] = {-kInfF, -kInfF, -kInfF};
    float lumMax = -kInfF;
    for (std::size_t i0 = 0; i0 < n; i0 += V) {
        for (int l = 0; l < V && i0 + l < n; ++l) {
            const double a = px[i0 + l];
            acc[0][l] += a;
            for (int j = 1; j < J; ++j) acc[j][l] += a * modes[(j - 1) * n + i0 + l];
        }
    }
    for (int x = 0; x < w; ++x) {
        const float* p = px + 3 * x;
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
        lumMax = std::max(lumMax, 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]);
    }
    for (int j = 0; j < J; ++j)
        for (int c = 0; c < 3; ++c) S[j * 3 + c] = acc[j][c] + acc[j][c + 3];
    for (int c = 0; c < 3; ++c) range.lo[c] = lo[c], range.hi[c] = hi[c];
    range.lumMax = lumMax;
}

// sum over n texels of L_c B_k (the texel's basis integral) into out[k * 3 + c] (added); 4
// texels a step.
template <int Order>
void soaFloat(const float* px, const SegmentTable& t, int n, double* out, RowRange& range) {
    constexpr int K = coefficientCount(Order);
    v4f acc[K][3];
    for (int k = 0; k < K; ++k) acc[k][0] = acc[k][1] = acc[k][2] = splat4(0.0f);
    v4f lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = splat4(kInfF), hi[c] = splat4(-kInfF);
    v4f lumMax = splat4(-kInfF);
    const v4f kr = splat4(0.2126f), kg = splat4(0.7152f), kb = splat4(0.0722f);
    auto step = [&](const v4f& R, const v4f& G, const v4f& B, const v4f* Bk) {
        for (int k = 0; k < K; ++k) {
            acc[k][0] += R * Bk[k];
            acc[k][1] += G * Bk[k];
            acc[k][2] += B * Bk[k];
        }
        lo[0] = vmin(lo[0], R), hi[0] = vmax(hi[0], R);
        lo[1] = vmin(lo[1], G), hi[1] = vmax(hi[1], G);
        lo[2] = vmin(lo[2], B), hi[2] = vmax(hi[2], B);
        lumMax = vmax(lumMax, kr * R + kg * G + kb * B);
    };
    int i0 = 0;
    for (; i0 + 4 <= n; i0 += 4) {
        v4f R, G, B, Bk[K];
        deinterleave4(px + 3 * i0, R, G, B);
        if (t.reversed) {
            const int a = t.aStart - i0 - 3;
            for (int k = 0; k < K; ++k) Bk[k] = reverse4(load4(t.B + k * t.stride + a));
        } else {
            for (int k = 0; k < K; ++k) Bk[k] = load4(t.B + k * t.stride + i0);
        }
        step(R, G, B, Bk);
    }
    if (i0 < n) {  // the last 1..3 texels, padded with a zero basis
        float r[4] = {}, g[4] = {}, b[4] = {}, bk[K][4] = {};
        for (int i = i0; i < n; ++i) {
            const int a = t.reversed ? t.aStart - i : i, l = i - i0;
            r[l] = px[3 * i], g[l] = px[3 * i + 1], b[l] = px[3 * i + 2];
            for (int k = 0; k < K; ++k) bk[k][l] = t.B[k * t.stride + a];
        }
        for (int l = n - i0; l < 4; ++l)
            r[l] = r[0], g[l] = g[0], b[l] = b[0];  // neutral for min/max
        v4f Bk[K];
        for (int k = 0; k < K; ++k) Bk[k] = load4(bk[k]);
        step(load4(r), load4(g), load4(b), Bk);
    }
    for (int k = 0; k < K; ++k)
        for (int c = 0; c < 3; ++c)
            out[k * 3 + c] += (double(acc[k][c][0]) + double(acc[k][c][1])) +
                              (double(acc[k][c][2]) + double(acc[k][c][3]));
    for (int c = 0; c < 3; ++c) range.lo[c] = hmin(lo[c]), range.hi[c] = hmax(hi[c]);
    range.lumMax = hmax(lumMax);
}

// Whether Y_k is even under x -> -x (its m: cosine terms of even m, sine terms of odd |m|).
constexpr bool evenInX(int k) {
    int l = 0;
    while ((l + 1) * (l + 1) <= k) ++l;
    const int m = k - l * l - l;
    if (m == 0) return true;
    const bool oddM = (m > 0 ? m : -m) % 2 == 1;
    return m > 0 ? !oddM : oddM;
}

// Texels a in [a0, a1) of a quadrant row and their mirror images in x, which share the table
// entry: harmonics even in x take E = L(right) + L(left), the odd ones O = L(right) - L(left),
// so the basis and the sums are computed once per pair. Right texel a at pr + 3a, its mirror
// at pl - 3a. Sums in the right-hand set (no mirror sign left to apply). N pairs a step.
template <class Ln, int Order>
PROBE_INLINE void pairBody(const float* pr, const float* pl, const SegmentTable& t, int a0, int a1,
                           double* out, RowRange& range) {
    using V = typename Ln::V;
    constexpr int K = coefficientCount(Order), N = Ln::N;
    V acc[K][3], lo[3], hi[3], lumMax, kr, kg, kb, zero;
    Ln::splat(0.0f, zero);
    for (int k = 0; k < K; ++k) acc[k][0] = acc[k][1] = acc[k][2] = zero;
    for (int c = 0; c < 3; ++c) Ln::splat(kInfF, lo[c]), Ln::splat(-kInfF, hi[c]);
    Ln::splat(-kInfF, lumMax);
    Ln::splat(0.2126f, kr);
    Ln::splat(0.7152f, kg);
    Ln::splat(0.0722f, kb);
    float tail[6 + K][N];  // padded last pairs: 3 + 3 channels, the basis
    int a = a0;
    while (a < a1) {
        V A[3], B[3], Bk[K];
        if (a + N <= a1) {
            Ln::texels(pr + 3 * a, false, A[0], A[1], A[2]);
            Ln::texels(pl - 3 * (a + N - 1), true, B[0], B[1], B[2]);
            for (int k = 0; k < K; ++k) Ln::load(t.B + k * t.stride + a, Bk[k]);
        } else {  // the last pairs, padded with a zero basis and copies of the first
            for (int l = 0; l < N; ++l) {
                const int i = a + l < a1 ? a + l : a;
                for (int c = 0; c < 3; ++c)
                    tail[c][l] = pr[3 * i + c], tail[3 + c][l] = pl[-3 * i + c];
                const bool real = a + l < a1;
                for (int k = 0; k < K; ++k) tail[6 + k][l] = real ? t.B[k * t.stride + i] : 0.0f;
            }
            for (int c = 0; c < 3; ++c) Ln::load(tail[c], A[c]), Ln::load(tail[3 + c], B[c]);
            for (int k = 0; k < K; ++k) Ln::load(tail[6 + k], Bk[k]);
        }
        a += N;
        const V E[3] = {A[0] + B[0], A[1] + B[1], A[2] + B[2]};
        const V O[3] = {A[0] - B[0], A[1] - B[1], A[2] - B[2]};
        for (int k = 0; k < K; ++k) {
            const V* src = evenInX(k) ? E : O;
            acc[k][0] += src[0] * Bk[k];
            acc[k][1] += src[1] * Bk[k];
            acc[k][2] += src[2] * Bk[k];
        }
        for (int c = 0; c < 3; ++c) {
            V t1;
            Ln::vmin(A[c], B[c], t1);
            Ln::vmin(lo[c], t1, lo[c]);
            Ln::vmax(A[c], B[c], t1);
            Ln::vmax(hi[c], t1, hi[c]);
        }
        const V la = kr * A[0] + kg * A[1] + kb * A[2], lb = kr * B[0] + kg * B[1] + kb * B[2];
        V lm;
        Ln::vmax(la, lb, lm);
        Ln::vmax(lumMax, lm, lumMax);
    }
    for (int k = 0; k < K; ++k)
        for (int c = 0; c < 3; ++c) {
            double sum = 0.0;
            for (int i = 0; i < N; i += 2)
                sum += double(Ln::lane(acc[k][c], i)) + double(Ln::lane(acc[k][c], i + 1));
            out[k * 3 + c] += sum;
        }
    for (int c = 0; c < 3; ++c) {
        float l0 = kInfF, h0 = -kInfF;
        for (int i = 0; i < N; ++i)
            l0 = std::min(l0, Ln::lane(lo[c], i)), h0 = std::max(h0, Ln::lane(hi[c], i));
        range.lo[c] = l0, range.hi[c] = h0;
    }
    float lm0 = -kInfF;
    for (int i = 0; i < N; ++i) lm0 = std::max(lm0, Ln::lane(lumMax, i));
    range.lumMax = lm0;
}

template <int Order>
void soaFloatPair(const float* pr, const float* pl, const SegmentTable& t, int a0, int a1,
                  double* out, RowRange& range) {
    pairBody<Lanes4, Order>(pr, pl, t, a0, a1, out, range);
}

#ifdef PROBE_HAVE_AVX2_KERNEL
template <int Order>
__attribute__((target("avx2"))) void soaPairAvx2(const float* pr, const float* pl,
                                                 const SegmentTable& t, int a0, int a1, double* out,
                                                 RowRange& range) {
    pairBody<Lanes8, Order>(pr, pl, t, a0, a1, out, range);
}
#endif

// The same in double (SumPrecision::Double, and segments whose float sums overflow).
template <int Order>
void soaDouble(const float* px, const SegmentTable& t, int n, double* out, RowRange& range) {
    constexpr int K = coefficientCount(Order);
    double acc[K][3] = {};
    float lo[3] = {kInfF, kInfF, kInfF}, hi[3] = {-kInfF, -kInfF, -kInfF};
    float lumMax = -kInfF;
    for (int i = 0; i < n; ++i) {
        const int a = t.reversed ? t.aStart - i : i;
        const float* p = px + 3 * i;
        const double r = p[0], g = p[1], b = p[2];
        for (int k = 0; k < K; ++k) {
            const std::size_t at = k * t.stride + a;
            const double Bk = t.Bd ? t.Bd[at] : double(t.B[at]);
            acc[k][0] += r * Bk;
            acc[k][1] += g * Bk;
            acc[k][2] += b * Bk;
        }
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
        lumMax = std::max(lumMax, 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]);
    }
    for (int k = 0; k < K; ++k)
        for (int c = 0; c < 3; ++c) out[k * 3 + c] += acc[k][c];
    for (int c = 0; c < 3; ++c) range.lo[c] = lo[c], range.hi[c] = hi[c];
    range.lumMax = lumMax;
}

template <template <int> class Pick, class F>
F byOrder(int order) {
    switch (order) {
        case 0:
            return Pick<0>::f;
        case 1:
            return Pick<1>::f;
        case 2:
            return Pick<2>::f;
        case 3:
            return Pick<3>::f;
        default:
            return Pick<4>::f;
    }
}
template <int O>
struct PickEqF {
    static constexpr EquirectFloatKernel f = equirectRowFloat<O>;
};
#ifdef PROBE_HAVE_AVX2_KERNEL
template <int O>
struct PickEqAvx2 {
    static constexpr EquirectFloatKernel f = equirectRowAvx2<O>;
};
#endif

template <int O>
struct PickEqD {
    static constexpr EquirectDoubleKernel f = equirectRowDouble<O>;
};
template <int O>
struct PickSoaF {
    static constexpr SoaKernel f = soaFloat<O>;
};
template <int O>
struct PickSoaD {
    static constexpr SoaKernel f = soaDouble<O>;
};
template <int O>
struct PickPair {
    static constexpr PairKernel f = soaFloatPair<O>;
};
#ifdef PROBE_HAVE_AVX2_KERNEL
template <int O>
struct PickPairAvx2 {
    static constexpr PairKernel f = soaPairAvx2<O>;
};
#endif

}  // namespace

// The 8-lane kernels where the CPU has AVX2 (PROBE_NO_AVX2=1 in the environment turns them
// off, for comparisons); their sums group lanes differently, so results differ from the 4-lane
// kernels' in the last bits (never with the thread count).
bool useAvx2() {
#ifdef PROBE_HAVE_AVX2_KERNEL
    static const bool yes = [] {
        const char* off = std::getenv("PROBE_NO_AVX2");
        return __builtin_cpu_supports("avx2") && !(off && *off && *off != '0');
    }();
    return yes;
#else
    return false;
#endif
}

RowKernels rowKernels(int order, int lanes) {
    RowKernels k;
    k.eqFloat = byOrder<PickEqF, EquirectFloatKernel>(order);
    k.pairF = byOrder<PickPair, PairKernel>(order);
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (lanes != 4 && useAvx2()) {
        k.eqFloat = byOrder<PickEqAvx2, EquirectFloatKernel>(order);
        k.pairF = byOrder<PickPairAvx2, PairKernel>(order);
    }
#else
    (void)lanes;
#endif
    k.eqDouble = byOrder<PickEqD, EquirectDoubleKernel>(order);
    k.soaF = byOrder<PickSoaF, SoaKernel>(order);
    k.soaD = byOrder<PickSoaD, SoaKernel>(order);
    return k;
}

}  // namespace probe::detail
