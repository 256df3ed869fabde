// Eq. 1-2: L_lm = sum_texels L(texel) Y_lm(dir) dOmega, over fixed chunks of 8 rows combined
// in chunk order. The scheme (tables, local bases, float lanes) is described in projection.h.
#include "probe/projection.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>
#include <thread>
#include <vector>

#include "probe/error.h"
#include "probe/sh.h"
#include "projection_tables.h"

namespace probe {

using namespace detail;

namespace {

constexpr int kRowsPerChunk = 8;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

// ---------------------------------------------------------------- kernels

// Normalisation K_lm (sqrt 2 included for m != 0) indexed by k = shIndex(l, m), m >= 0.
template <typename A>
const A* normTable() {
    static const auto table = [] {
        std::vector<A> t(kMaxCoefficients, A(0));
        for (int l = 0; l <= kMaxOrder; ++l)
            for (int m = 0; m <= l; ++m) t[shIndex(l, m)] = A(shNormalization(l, m));
        return t;
    }();
    return table.data();
}

constexpr double doubleFactorial(int m) {
    double q = 1.0;
    for (int i = 1; i <= m; ++i) q *= 2.0 * i - 1.0;
    return q;
}

// Four float lanes (SSE2 on any x86-64, NEON on ARM); GCC and Clang vector extensions.
typedef float v4f __attribute__((vector_size(16)));
typedef float v8f __attribute__((vector_size(32)));
inline v4f splat4(float x) { return v4f{x, x, x, x}; }

// The scalar of a lane type: float for the vectors, else itself. Vector-scalar arithmetic
// broadcasts, so the basis below is written once for double, float and the vectors.
template <typename A> struct ScalarOf { using type = A; };
template <> struct ScalarOf<v4f> { using type = float; };
template <> struct ScalarOf<v8f> { using type = float; };

// Y_k(x, y, z) for k < (Order+1)^2: the construction of sh.cpp, unrolled by the compiler.
template <typename A, int Order>
inline __attribute__((always_inline)) void basis(const A& x, const A& y, const A& z, const A* norm,
                                                 A* out) {
    using Sc = typename ScalarOf<A>::type;
    // Lane values from scalars: z * 0 + c is exactly c for the finite z of a direction.
    const A zero = z * Sc(0);
    A C[Order + 1], S[Order + 1];
    C[0] = zero + Sc(1);
    S[0] = zero;
    for (int m = 1; m <= Order; ++m) {
        C[m] = x * C[m - 1] - y * S[m - 1];
        S[m] = x * S[m - 1] + y * C[m - 1];
    }
    for (int m = 0; m <= Order; ++m) {
        A qPrev = zero, q = zero + Sc(doubleFactorial(m));
        for (int l = m; l <= Order; ++l) {
            if (l == m + 1) {
                const A next = Sc(2 * m + 1) * z * q;
                qPrev = q;
                q = next;
            } else if (l > m + 1) {
                const A next =
                    (Sc(2 * l - 1) * z * q - Sc(l + m - 1) * qPrev) * Sc(1.0 / (l - m));
                qPrev = q;
                q = next;
            }
            const A kq = norm[shIndex(l, m)] * q;
            if (m == 0) {
                out[shIndex(l, 0)] = kq;
            } else {
                out[shIndex(l, m)] = kq * C[m];
                out[shIndex(l, -m)] = kq * S[m];
            }
        }
    }
}

inline v4f load4(const float* p) {
    v4f v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
inline v4f vmin(v4f a, v4f b) { return a < b ? a : b; }
inline v4f vmax(v4f a, v4f b) { return a > b ? a : b; }
inline v4f reverse4(v4f a) { return __builtin_shufflevector(a, a, 3, 2, 1, 0); }

// 12 interleaved floats (4 texels r g b) -> R, G, B, with shuffles of the form of SSE's shufps
// (two lanes from each operand): a = r0 g0 b0 r1, b = g1 b1 r2 g2, c = b2 r3 g3 b3.
inline void deinterleave4(const float* p, v4f& R, v4f& G, v4f& B) {
    const v4f a = load4(p), b = load4(p + 4), c = load4(p + 8);
    const v4f bc21 = __builtin_shufflevector(b, c, 2, 2, 5, 5);  // b2 b2 c1 c1
    R = __builtin_shufflevector(a, bc21, 0, 3, 5, 6);             // a0 a3 b2 c1
    const v4f ab10 = __builtin_shufflevector(a, b, 1, 1, 4, 4);  // a1 a1 b0 b0
    const v4f bc32 = __builtin_shufflevector(b, c, 3, 3, 6, 6);  // b3 b3 c2 c2
    G = __builtin_shufflevector(ab10, bc32, 0, 2, 4, 6);          // a1 b0 b3 c2
    const v4f ab21 = __builtin_shufflevector(a, b, 2, 2, 5, 5);  // a2 a2 b1 b1
    B = __builtin_shufflevector(ab21, c, 0, 2, 4, 7);             // a2 b1 c0 c3
}

struct RowRange {
    float lo[3], hi[3];
    float lumMax;  // float Rec. 709 luminance: a filter; the peak itself is found in double
};

inline float hmin(v4f v) { return std::min(std::min(v[0], v[1]), std::min(v[2], v[3])); }
inline float hmax(v4f v) { return std::max(std::max(v[0], v[1]), std::max(v[2], v[3])); }

// Lane policies of the equirect kernel: 4 lanes (SSE2, any x86-64) and 8 lanes (AVX2, chosen
// at run time). Out-parameters, never 32-byte vectors by value (the psABI of non-AVX code).
#define PROBE_INLINE inline __attribute__((always_inline))

struct Lanes4 {
    using V = v4f;
    static constexpr int N = 4;
    static PROBE_INLINE void load(const float* p, V& v) { std::memcpy(&v, p, sizeof v); }
    static PROBE_INLINE void splat(float x, V& v) { v = V{x, x, x, x}; }
    static PROBE_INLINE void vmin(const V& a, const V& b, V& r) { r = a < b ? a : b; }
    static PROBE_INLINE void vmax(const V& a, const V& b, V& r) { r = a > b ? a : b; }
    // Texels t .. t+3 (p = their first float), deinterleaved; reversed: t+3 .. t.
    static PROBE_INLINE void texels(const float* p, bool reversed, V& R, V& G, V& B) {
        deinterleave4(p, R, G, B);
        if (reversed) {
            R = reverse4(R);
            G = reverse4(G);
            B = reverse4(B);
        }
    }
    static PROBE_INLINE float lane(const V& v, int i) { return v[i]; }
};

struct Lanes8 {
    using V = v8f;
    static constexpr int N = 8;
    static PROBE_INLINE void load(const float* p, V& v) { std::memcpy(&v, p, sizeof v); }
    static PROBE_INLINE void splat(float x, V& v) { v = V{x, x, x, x, x, x, x, x}; }
    static PROBE_INLINE void vmin(const V& a, const V& b, V& r) { r = a < b ? a : b; }
    static PROBE_INLINE void vmax(const V& a, const V& b, V& r) { r = a > b ? a : b; }
    static PROBE_INLINE void join(const float* lo, const float* hi, V& v) {
        const v4f a = load4(lo), b = load4(hi);
        v = __builtin_shufflevector(a, b, 0, 1, 2, 3, 4, 5, 6, 7);
    }
    // Texels t .. t+7 (p = their first float); each 128-bit half is deinterleaved as Lanes4
    // does (in-lane shuffles only). Reversed: the halves are loaded swapped, then each reversed.
    static PROBE_INLINE void texels(const float* p, bool reversed, V& R, V& G, V& B) {
        const float* first = reversed ? p + 12 : p;
        const float* second = reversed ? p : p + 12;
        V a, b, c;
        join(first, second, a);
        join(first + 4, second + 4, b);
        join(first + 8, second + 8, c);
        const V bc21 = __builtin_shufflevector(b, c, 2, 2, 9, 9, 6, 6, 13, 13);
        R = __builtin_shufflevector(a, bc21, 0, 3, 9, 10, 4, 7, 13, 14);
        const V ab10 = __builtin_shufflevector(a, b, 1, 1, 8, 8, 5, 5, 12, 12);
        const V bc32 = __builtin_shufflevector(b, c, 3, 3, 10, 10, 7, 7, 14, 14);
        G = __builtin_shufflevector(ab10, bc32, 0, 2, 8, 10, 4, 6, 12, 14);
        const V ab21 = __builtin_shufflevector(a, b, 2, 2, 9, 9, 6, 6, 13, 13);
        B = __builtin_shufflevector(ab21, c, 0, 2, 8, 11, 4, 6, 12, 15);
        if (reversed) {
            R = __builtin_shufflevector(R, R, 3, 2, 1, 0, 7, 6, 5, 4);
            G = __builtin_shufflevector(G, G, 3, 2, 1, 0, 7, 6, 5, 4);
            B = __builtin_shufflevector(B, B, 3, 2, 1, 0, 7, 6, 5, 4);
        }
    }
    static PROBE_INLINE float lane(const V& v, int i) { return v[i]; }
};

// One equirect row: S[j * 3 + c] = sum_x L_c(x) mode_j(x) for the 2 Order + 1 Fourier modes.
// Columns x and W-1-x have phi and -phi: with E = L(x) + L(W-1-x) and O = L(x) - L(W-1-x),
// the cosine sums take E and the sine sums O, over half the row; N column pairs a step, the
// last few pairs (and the middle column of an odd width) in scalar float.
template <class Ln, int Order>
PROBE_INLINE void equirectRowBody(const float* px, int w, const float* modes, int stride,
                                  double* S, RowRange& range) {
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
        for (int c = 0; c < 3; ++c) loTail[c] = std::min(loTail[c], p[c]), hiTail[c] = std::max(hiTail[c], p[c]);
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

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PROBE_HAVE_AVX2_KERNEL 1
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

// Texel i of a quadrant segment reads table column `reversed ? aStart - i : i`.
struct SegmentTable {
    const float *X, *Y, *Z, *W;
    bool reversed;
    int aStart;
};

// sum over n texels of L_c omega Y_k(x, y, z) into out[k * 3 + c] (added); 4 texels a step.
template <int Order>
void soaFloat(const float* px, const SegmentTable& t, int n, double* out, RowRange& range) {
    constexpr int K = coefficientCount(Order);
    static const float* norm = normTable<float>();
    v4f nk[K];
    for (int k = 0; k < K; ++k) nk[k] = splat4(norm[k]);
    v4f acc[K][3];
    for (int k = 0; k < K; ++k) acc[k][0] = acc[k][1] = acc[k][2] = splat4(0.0f);
    v4f lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = splat4(kInfF), hi[c] = splat4(-kInfF);
    v4f lumMax = splat4(-kInfF);
    const v4f kr = splat4(0.2126f), kg = splat4(0.7152f), kb = splat4(0.0722f);
    auto step = [&](const v4f& R, const v4f& G, const v4f& B, const v4f& x, const v4f& y,
                    const v4f& z, const v4f& w) {
        v4f Yk[K];
        basis<v4f, Order>(x, y, z, nk, Yk);
        const v4f r = R * w, g = G * w, b = B * w;
        for (int k = 0; k < K; ++k) {
            acc[k][0] += r * Yk[k];
            acc[k][1] += g * Yk[k];
            acc[k][2] += b * Yk[k];
        }
        lo[0] = vmin(lo[0], R), hi[0] = vmax(hi[0], R);
        lo[1] = vmin(lo[1], G), hi[1] = vmax(hi[1], G);
        lo[2] = vmin(lo[2], B), hi[2] = vmax(hi[2], B);
        lumMax = vmax(lumMax, kr * R + kg * G + kb * B);
    };
    int i0 = 0;
    for (; i0 + 4 <= n; i0 += 4) {
        v4f R, G, B;
        deinterleave4(px + 3 * i0, R, G, B);
        if (t.reversed) {
            const int a = t.aStart - i0 - 3;
            step(R, G, B, reverse4(load4(t.X + a)), reverse4(load4(t.Y + a)),
                 reverse4(load4(t.Z + a)), reverse4(load4(t.W + a)));
        } else {
            step(R, G, B, load4(t.X + i0), load4(t.Y + i0), load4(t.Z + i0), load4(t.W + i0));
        }
    }
    if (i0 < n) {  // the last 1..3 texels, padded with zero solid angle and radiance
        float r[4] = {}, g[4] = {}, b[4] = {}, x[4] = {}, y[4] = {}, z[4] = {}, w[4] = {};
        for (int i = i0; i < n; ++i) {
            const int a = t.reversed ? t.aStart - i : i, l = i - i0;
            r[l] = px[3 * i], g[l] = px[3 * i + 1], b[l] = px[3 * i + 2];
            x[l] = t.X[a], y[l] = t.Y[a], z[l] = t.Z[a], w[l] = t.W[a];
        }
        for (int l = n - i0; l < 4; ++l) r[l] = r[0], g[l] = g[0], b[l] = b[0];  // neutral for min/max
        step(load4(r), load4(g), load4(b), load4(x), load4(y), load4(z), load4(w));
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
    static const float* norm = normTable<float>();
    V nk[K], acc[K][3], lo[3], hi[3], lumMax, kr, kg, kb, zero;
    for (int k = 0; k < K; ++k) Ln::splat(norm[k], nk[k]);
    Ln::splat(0.0f, zero);
    for (int k = 0; k < K; ++k) acc[k][0] = acc[k][1] = acc[k][2] = zero;
    for (int c = 0; c < 3; ++c) Ln::splat(kInfF, lo[c]), Ln::splat(-kInfF, hi[c]);
    Ln::splat(-kInfF, lumMax);
    Ln::splat(0.2126f, kr);
    Ln::splat(0.7152f, kg);
    Ln::splat(0.0722f, kb);
    float tail[10][N];  // padded last pairs: 3 + 3 channels, x, y, z, w
    int a = a0;
    while (a < a1) {
        V A[3], B[3], x, y, z, w;
        if (a + N <= a1) {
            Ln::texels(pr + 3 * a, false, A[0], A[1], A[2]);
            Ln::texels(pl - 3 * (a + N - 1), true, B[0], B[1], B[2]);
            Ln::load(t.X + a, x), Ln::load(t.Y + a, y), Ln::load(t.Z + a, z), Ln::load(t.W + a, w);
        } else {  // the last pairs, padded with zero solid angle and copies of the first
            for (int l = 0; l < N; ++l) {
                const int i = a + l < a1 ? a + l : a;
                for (int c = 0; c < 3; ++c) tail[c][l] = pr[3 * i + c], tail[3 + c][l] = pl[-3 * i + c];
                const bool real = a + l < a1;
                tail[6][l] = real ? t.X[i] : 0.0f, tail[7][l] = real ? t.Y[i] : 0.0f;
                tail[8][l] = real ? t.Z[i] : 0.0f, tail[9][l] = real ? t.W[i] : 0.0f;
            }
            for (int c = 0; c < 3; ++c) Ln::load(tail[c], A[c]), Ln::load(tail[3 + c], B[c]);
            Ln::load(tail[6], x), Ln::load(tail[7], y), Ln::load(tail[8], z), Ln::load(tail[9], w);
        }
        a += N;
        V Yk[K];
        basis<V, Order>(x, y, z, nk, Yk);
        const V E[3] = {(A[0] + B[0]) * w, (A[1] + B[1]) * w, (A[2] + B[2]) * w};
        const V O[3] = {(A[0] - B[0]) * w, (A[1] - B[1]) * w, (A[2] - B[2]) * w};
        for (int k = 0; k < K; ++k) {
            const V* src = evenInX(k) ? E : O;
            acc[k][0] += src[0] * Yk[k];
            acc[k][1] += src[1] * Yk[k];
            acc[k][2] += src[2] * Yk[k];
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
            for (int i = 0; i < N; i += 2) sum += double(Ln::lane(acc[k][c], i)) + double(Ln::lane(acc[k][c], i + 1));
            out[k * 3 + c] += sum;
        }
    for (int c = 0; c < 3; ++c) {
        float l0 = kInfF, h0 = -kInfF;
        for (int i = 0; i < N; ++i) l0 = std::min(l0, Ln::lane(lo[c], i)), h0 = std::max(h0, Ln::lane(hi[c], i));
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
__attribute__((target("avx2"))) void soaPairAvx2(const float* pr, const float* pl, const SegmentTable& t,
                                                  int a0, int a1, double* out, RowRange& range) {
    pairBody<Lanes8, Order>(pr, pl, t, a0, a1, out, range);
}
#endif

// The same in double (SumPrecision::Double, and segments whose float sums overflow).
template <int Order>
void soaDouble(const float* px, const SegmentTable& t, int n, double* out, RowRange& range) {
    constexpr int K = coefficientCount(Order);
    const double* norm = normTable<double>();
    double acc[K][3] = {};
    float lo[3] = {kInfF, kInfF, kInfF}, hi[3] = {-kInfF, -kInfF, -kInfF};
    float lumMax = -kInfF;
    for (int i = 0; i < n; ++i) {
        const int a = t.reversed ? t.aStart - i : i;
        const float* p = px + 3 * i;
        double Yk[K];
        basis<double, Order>(t.X[a], t.Y[a], t.Z[a], norm, Yk);
        const double w = t.W[a];
        const double r = p[0] * w, g = p[1] * w, b = p[2] * w;
        for (int k = 0; k < K; ++k) {
            acc[k][0] += r * Yk[k];
            acc[k][1] += g * Yk[k];
            acc[k][2] += b * Yk[k];
        }
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
        lumMax = std::max(lumMax, 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2]);
    }
    for (int k = 0; k < K; ++k)
        for (int c = 0; c < 3; ++c) out[k * 3 + c] += acc[k][c];
    for (int c = 0; c < 3; ++c) range.lo[c] = lo[c], range.hi[c] = hi[c];
    range.lumMax = lumMax;
}

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

// Kernel tables by (precision, order).
using EquirectFloatKernel = void (*)(const float*, int, const float*, int, double*, RowRange&);
using EquirectDoubleKernel = void (*)(const float*, int, const double*, double*, RowRange&);
using SoaKernel = void (*)(const float*, const SegmentTable&, int, double*, RowRange&);

template <template <int> class Pick, class F>
F byOrder(int order) {
    switch (order) {
        case 0: return Pick<0>::f;
        case 1: return Pick<1>::f;
        case 2: return Pick<2>::f;
        case 3: return Pick<3>::f;
        default: return Pick<4>::f;
    }
}
template <int O> struct PickEqF { static constexpr EquirectFloatKernel f = equirectRowFloat<O>; };
#ifdef PROBE_HAVE_AVX2_KERNEL
template <int O> struct PickEqAvx2 { static constexpr EquirectFloatKernel f = equirectRowAvx2<O>; };
#endif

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
template <int O> struct PickEqD { static constexpr EquirectDoubleKernel f = equirectRowDouble<O>; };
template <int O> struct PickSoaF { static constexpr SoaKernel f = soaFloat<O>; };
template <int O> struct PickSoaD { static constexpr SoaKernel f = soaDouble<O>; };
using PairKernel = void (*)(const float*, const float*, const SegmentTable&, int, int, double*, RowRange&);
template <int O> struct PickPair { static constexpr PairKernel f = soaFloatPair<O>; };
#ifdef PROBE_HAVE_AVX2_KERNEL
template <int O> struct PickPairAvx2 { static constexpr PairKernel f = soaPairAvx2<O>; };
#endif

bool allFinite(const double* v, int n) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

// ---------------------------------------------------------------- per-chunk sums

struct ChunkSums {
    std::vector<double> L;  // sets x K x 3, in the local bases
    double min[3] = {kInf, kInf, kInf};
    double max[3] = {-kInf, -kInf, -kInf};
    double peakLuminance = -kInf;
    float peakFloat = -kInfF;  // the float luminance that ranks texels (table kernels)
    int peakX = -1, peakY = -1;
    // Per-texel mode only (the tables know these otherwise).
    double weighted[3] = {0, 0, 0};
    double solidAngle = 0.0;
    std::size_t texels = 0;
};

}  // namespace

// ---------------------------------------------------------------- the projector

struct Projector::State {
    Layout layout;
    int w = 0, h = 0;
    ProjectOptions options;
    int K = 0;
    int sets = 1;  // local sums per chunk
    std::shared_ptr<const EquirectTables> equirect;
    std::shared_ptr<const QuadrantTables> quadrant;
    std::vector<CubeCell> cells;
    std::vector<ChunkSums> chunks;
    int next = 0;
    EquirectFloatKernel eqFloat = nullptr;
    EquirectDoubleKernel eqDouble = nullptr;
    SoaKernel soaF = nullptr, soaD = nullptr;
    PairKernel pairF = nullptr;

    bool perTexel() const { return options.geometry == GeometrySource::PerTexel; }
    bool isCube() const {
        return layout == Layout::Cross || layout == Layout::Strip || layout == Layout::Faces;
    }

    void processRow(int y, const float* px, ChunkSums& s) const;
    void equirectRow(int y, const float* px, ChunkSums& s) const;
    void segment(int y, int x0, int count, int b, bool left, int set, const float* px,
                 ChunkSums& s) const;
    void halves(int y, int x0, int end, int b, int set, const float* px, ChunkSums& s) const;
    void perTexelRow(int y, const float* px, ChunkSums& s) const;
    void finishRange(int y, int x0, int n, const float* px, const RowRange& r, ChunkSums& s) const;
};

// Min, max, and the peak: the first texel of largest float Rec. 709 luminance
// (0.2126 r + 0.7152 g) + 0.0722 b, the kernels' expression; only a segment whose largest
// value beats the chunk's best is searched again, for the texel.
void Projector::State::finishRange(int y, int x0, int n, const float* px, const RowRange& r,
                                   ChunkSums& s) const {
    for (int c = 0; c < 3; ++c) {
        s.min[c] = std::min(s.min[c], double(r.lo[c]));
        s.max[c] = std::max(s.max[c], double(r.hi[c]));
    }
    if (!(r.lumMax > s.peakFloat)) return;
    for (int i = 0; i < n; ++i) {
        const float* p = px + 3 * i;
        const float v = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
        if (v > s.peakFloat) {
            s.peakFloat = v;
            s.peakLuminance = luminance(p);
            s.peakX = x0 + i;
            s.peakY = y;
        }
    }
}

void Projector::State::equirectRow(int y, const float* px, ChunkSums& s) const {
    const EquirectTables& t = *equirect;
    const int order = options.order, J = modeCount(order);
    double S[modeCount(kMaxOrder) * 3];
    RowRange range;
    if (options.precision == SumPrecision::Float) {
        eqFloat(px, w, t.modes.data(), t.modeStride, S, range);
        if (!allFinite(S, J * 3)) eqDouble(px, w, t.modesDouble.data(), S, range);  // overflow
    } else {
        eqDouble(px, w, t.modesDouble.data(), S, range);
    }
    const double* rf = &t.rowFactor[std::size_t(y) * kPairs];
    double* L = s.L.data();
    for (int l = 0; l <= order; ++l) {
        const double f0 = rf[pairIndex(l, 0)];
        for (int c = 0; c < 3; ++c) L[shIndex(l, 0) * 3 + c] += f0 * S[c];
        for (int m = 1; m <= l; ++m) {
            const double f = rf[pairIndex(l, m)];
            for (int c = 0; c < 3; ++c) {
                L[shIndex(l, m) * 3 + c] += f * S[(2 * m - 1) * 3 + c];
                L[shIndex(l, -m) * 3 + c] += f * S[(2 * m) * 3 + c];
            }
        }
    }
    finishRange(y, 0, w, px, range, s);
}

// `count` texels of quadrant row b starting at image column x0; `left`: mirrored in x (the
// table is read backwards from column odd + count - 1).
void Projector::State::segment(int y, int x0, int count, int b, bool left, int set,
                               const float* px, ChunkSums& s) const {
    if (count <= 0) return;
    const QuadrantTables& q = *quadrant;
    const std::size_t row = std::size_t(b) * q.quadrant;
    const SegmentTable table{&q.x[row], &q.y[row], &q.z[row], &q.w[row], left, q.odd + count - 1};
    const float* p = px + std::size_t(3) * x0;
    const int K3 = K * 3;
    double* L = &s.L[std::size_t(set) * K3];
    RowRange range;
    if (options.precision == SumPrecision::Float) {
        double part[kMaxCoefficients * 3] = {};
        soaF(p, table, count, part, range);
        if (!allFinite(part, K3)) {  // overflow of float lanes: again in double
            std::fill(part, part + K3, 0.0);
            soaD(p, table, count, part, range);
        }
        for (int i = 0; i < K3; ++i) L[i] += part[i];
    } else {
        soaD(p, table, count, L, range);
    }
    finishRange(y, x0, count, p, range, s);
}

// One quadrant row's texels a < end on both sides of the vertical axis of a disc or face
// whose first column is x0: left pixels [x0 + quadrant - end, x0 + half), right pixels
// [x0 + half, x0 + half + end). Float sums fold mirrored pairs (soaFloatPair); double sums,
// and float sums that overflow, take the two sides apart.
void Projector::State::halves(int y, int x0, int end, int b, int set, const float* px,
                              ChunkSums& s) const {
    const QuadrantTables& q = *quadrant;
    const int odd = q.odd;
    const int leftStart = x0 + q.quadrant - end, leftCount = end - odd, right = x0 + q.half;
    if (options.precision == SumPrecision::Double || end <= odd) {
        segment(y, leftStart, leftCount, b, true, set + 1, px, s);
        segment(y, right, end, b, false, set, px, s);
        return;
    }
    const std::size_t row = std::size_t(b) * q.quadrant;
    const SegmentTable table{&q.x[row], &q.y[row], &q.z[row], &q.w[row], false, 0};
    const int K3 = K * 3;
    double part[kMaxCoefficients * 3] = {};
    RowRange range;
    // Right texel a at column right + a; its mirror at x0 + quadrant - 1 - a.
    pairF(px + std::size_t(3) * right, px + std::size_t(3) * (x0 + q.quadrant - 1), table, odd, end, part, range);
    if (!allFinite(part, K3)) {  // overflow of float lanes: each side again, in double
        segment(y, leftStart, leftCount, b, true, set + 1, px, s);
        segment(y, right, end, b, false, set, px, s);
        return;
    }
    double* L = &s.L[std::size_t(set) * K3];
    for (int i = 0; i < K3; ++i) L[i] += part[i];
    finishRange(y, leftStart, leftCount, px + std::size_t(3) * leftStart, range, s);
    if (odd) segment(y, right, 1, b, false, set, px, s);  // the centre column, x = 0
    finishRange(y, right + odd, end - odd, px + std::size_t(3) * (right + odd), range, s);
}

void Projector::State::perTexelRow(int y, const float* pixels, ChunkSums& s) const {
    double Y[kMaxCoefficients];
    const int n = K;
    for (int x = 0; x < w; ++x) {
        const TexelGeometry g = texelGeometry(layout, w, h, x, y);
        double omega = g.solidAngle;
        if (options.solidAngles == SolidAngleRule::Midpoint && omega > 0.0) {
            // Midpoint rule: Jacobian at the centre times the texel's area.
            if (layout == Layout::Equirect) {
                const double st = std::sqrt(std::max(0.0, 1.0 - g.direction.y * g.direction.y));
                omega = (2 * std::numbers::pi / w) * (std::numbers::pi / h) * st;
            }
        }
        if (omega <= 0.0) continue;
        const float* p = pixels + 3 * x;
        shEvaluate(options.order, g.direction, Y);
        const double r = p[0] * omega, gg = p[1] * omega, b = p[2] * omega;
        for (int k = 0; k < n; ++k) {
            s.L[k * 3 + 0] += r * Y[k];
            s.L[k * 3 + 1] += gg * Y[k];
            s.L[k * 3 + 2] += b * Y[k];
        }
        s.weighted[0] += r;
        s.weighted[1] += gg;
        s.weighted[2] += b;
        s.solidAngle += omega;
        for (int c = 0; c < 3; ++c) {
            s.min[c] = std::min(s.min[c], double(p[c]));
            s.max[c] = std::max(s.max[c], double(p[c]));
        }
        const double lum = luminance(p);
        if (lum > s.peakLuminance) {
            s.peakLuminance = lum;
            s.peakX = x;
            s.peakY = y;
        }
        ++s.texels;
    }
}

void Projector::State::processRow(int y, const float* px, ChunkSums& s) const {
    if (perTexel()) return perTexelRow(y, px, s);
    if (layout == Layout::Equirect) return equirectRow(y, px, s);
    const QuadrantTables& q = *quadrant;
    const auto rowOf = [&](int j, int& b, bool& upper) {
        upper = j < q.half;
        b = upper ? q.side - 1 - j - q.half : j - q.half;
    };
    if (!isCube()) {
        int b;
        bool upper;
        rowOf(y, b, upper);
        const int set = upper ? 2 : 0;
        halves(y, 0, q.extent[b], b, set, px, s);
        return;
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
        const CubeCell& cell = cells[c];
        if (y < cell.y0 || y >= cell.y0 + cell.size) continue;
        int b;
        bool upper;
        rowOf(y - cell.y0, b, upper);
        const int set = int(c) * 4 + (upper ? 2 : 0);
        halves(y, cell.x0, q.quadrant, b, set, px, s);
    }
}

Projector::Projector(Layout layout, int width, int height, const ProjectOptions& options)
    : state_(std::make_unique<State>()) {
    if (options.order < 0 || options.order > kMaxOrder)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "order must be 0.." + std::to_string(kMaxOrder));
    (void)chooseLayout(layout, width, height);  // shape check
    State& s = *state_;
    s.layout = layout;
    s.w = width;
    s.h = height;
    s.options = options;
    s.K = coefficientCount(options.order);
    s.eqFloat = byOrder<PickEqF, EquirectFloatKernel>(options.order);
    s.pairF = byOrder<PickPair, PairKernel>(options.order);
#ifdef PROBE_HAVE_AVX2_KERNEL
    if (options.lanes != 4 && useAvx2()) {
        s.eqFloat = byOrder<PickEqAvx2, EquirectFloatKernel>(options.order);
        s.pairF = byOrder<PickPairAvx2, PairKernel>(options.order);
    }
#endif
    s.eqDouble = byOrder<PickEqD, EquirectDoubleKernel>(options.order);
    s.soaF = byOrder<PickSoaF, SoaKernel>(options.order);
    s.soaD = byOrder<PickSoaD, SoaKernel>(options.order);
    if (!s.perTexel()) {
        if (layout == Layout::Equirect) {
            s.equirect = equirectTables(width, height, options.solidAngles);
        } else if (layout == Layout::Angular || layout == Layout::MirrorBall) {
            s.quadrant = quadrantTables(layout, width, options.solidAngles);
            s.sets = 4;
        } else {
            s.cells = cubeCells(layout, width, height);
            s.quadrant = quadrantTables(Layout::Cross, s.cells[0].size, options.solidAngles);
            s.sets = 4 * int(s.cells.size());
        }
    }
    const int chunks = (height + kRowsPerChunk - 1) / kRowsPerChunk;
    s.chunks.resize(chunks);
}

Projector::~Projector() = default;
Projector::Projector(Projector&&) noexcept = default;
Projector& Projector::operator=(Projector&&) noexcept = default;

int Projector::nextRow() const { return state_->next; }

void Projector::addRows(int y0, int count, const float* rgb) {
    State& s = *state_;
    if (y0 != s.next || count < 0 || y0 + count > s.h)
        throw Error(ErrorKind::Internal, "internal",
                    "projector rows out of order: got " + std::to_string(y0) + ", expected " +
                        std::to_string(s.next));
    if (count == 0) return;
    const int cFirst = y0 / kRowsPerChunk, cLast = (y0 + count - 1) / kRowsPerChunk;
    const int n = cLast - cFirst + 1;
    const std::size_t rowFloats = std::size_t(3) * s.w;
    const std::size_t setFloats = std::size_t(s.sets) * s.K * 3;
    std::atomic<int> next{0};
    auto worker = [&] {
        for (int i = next++; i < n; i = next++) {
            const int c = cFirst + i;
            ChunkSums& sums = s.chunks[c];
            if (sums.L.empty()) sums.L.assign(setFloats, 0.0);
            const int r0 = std::max(y0, c * kRowsPerChunk);
            const int r1 = std::min(y0 + count, (c + 1) * kRowsPerChunk);
            for (int y = r0; y < r1; ++y)
                s.processRow(y, rgb + std::size_t(y - y0) * rowFloats, sums);
        }
    };
    int threads = s.options.threads;
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, n);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    s.next = y0 + count;
}

Projection Projector::finish() {
    State& s = *state_;
    if (s.next != s.h)
        throw Error(ErrorKind::Internal, "internal",
                    "projector finished after " + std::to_string(s.next) + " of " +
                        std::to_string(s.h) + " rows");
    const int K = s.K;
    const std::size_t setFloats = std::size_t(s.sets) * K * 3;
    ChunkSums total;
    total.L.assign(setFloats, 0.0);
    for (const ChunkSums& c : s.chunks) {  // chunk order: the same whatever the thread count
        if (c.L.empty()) continue;
        for (std::size_t i = 0; i < setFloats; ++i) total.L[i] += c.L[i];
        for (int ch = 0; ch < 3; ++ch) {
            total.min[ch] = std::min(total.min[ch], c.min[ch]);
            total.max[ch] = std::max(total.max[ch], c.max[ch]);
            total.weighted[ch] += c.weighted[ch];
        }
        total.solidAngle += c.solidAngle;
        total.texels += c.texels;
        if (s.perTexel() ? c.peakLuminance > total.peakLuminance : c.peakFloat > total.peakFloat) {
            total.peakLuminance = c.peakLuminance;
            total.peakFloat = c.peakFloat;
            total.peakX = c.peakX;
            total.peakY = c.peakY;
        }
    }

    // Local sums -> paper basis: mirror signs per set, then the group's basis transform.
    std::vector<double> paper(std::size_t(K) * 3, 0.0);
    auto addGroup = [&](int firstSet, int setCount, const std::vector<double>* T) {
        std::vector<double> local(std::size_t(K) * 3, 0.0);
        for (int q = 0; q < setCount; ++q) {
            const double* L = &total.L[std::size_t(firstSet + q) * K * 3];
            for (int l = 0; l * l < K; ++l)
                for (int m = -l; m <= l; ++m) {
                    const int k = shIndex(l, m);
                    const double sign = ((q & 1) ? mirrorSignX(m) : 1.0) * ((q & 2) ? mirrorSignY(m) : 1.0);
                    for (int c = 0; c < 3; ++c) local[k * 3 + c] += sign * L[k * 3 + c];
                }
        }
        for (int k = 0; k < K; ++k)
            for (int c = 0; c < 3; ++c) {
                if (!T) {
                    paper[k * 3 + c] += local[k * 3 + c];
                    continue;
                }
                double v = 0.0;
                for (int j = 0; j < K; ++j) v += (*T)[std::size_t(k) * K + j] * local[j * 3 + c];
                paper[k * 3 + c] += v;
            }
    };
    double solidAngleSum = 0.0;
    std::size_t texels = 0;
    if (s.perTexel()) {
        addGroup(0, 1, nullptr);
        solidAngleSum = total.solidAngle;
        texels = total.texels;
    } else if (s.layout == Layout::Equirect) {
        AxisMap P;  // paper d = (-l.x, l.z, l.y)
        P.from = {0, 2, 1};
        P.sign = {-1, 1, 1};
        const std::vector<double> T = basisTransform(P, s.options.order);
        addGroup(0, 1, &T);
        solidAngleSum = s.equirect->solidAngleSum;
        texels = s.equirect->texels;
    } else if (!s.isCube()) {
        addGroup(0, 4, nullptr);
        solidAngleSum = s.quadrant->solidAngleSum;
        texels = s.quadrant->texels;
    } else {
        for (std::size_t c = 0; c < s.cells.size(); ++c) {
            const std::vector<double> T = basisTransform(s.cells[c].P, s.options.order);
            addGroup(int(c) * 4, 4, &T);
        }
        solidAngleSum = 6.0 * s.quadrant->solidAngleSum;
        texels = 6 * s.quadrant->texels;
    }

    Projection out{RadianceSH(s.options.order), {}};
    for (int k = 0; k < K; ++k) out.radiance.L[k] = {paper[k * 3], paper[k * 3 + 1], paper[k * 3 + 2]};
    ProjectionStats& st = out.stats;
    st.solidAngleSum = solidAngleSum;
    st.texels = texels;
    if (texels > 0 && total.peakX >= 0) {
        st.min = {total.min[0], total.min[1], total.min[2]};
        st.max = {total.max[0], total.max[1], total.max[2]};
        if (s.perTexel()) {
            const double inv = 1.0 / total.solidAngle;
            st.mean = {total.weighted[0] * inv, total.weighted[1] * inv, total.weighted[2] * inv};
        } else {
            // sum L omega = L00 / Y00.
            st.mean = out.radiance.L[0] / (shNormalization(0, 0) * solidAngleSum);
        }
        st.peakLuminance = total.peakLuminance;
        st.peakDirection = texelGeometry(s.layout, s.w, s.h, total.peakX, total.peakY).direction;
    }
    return out;
}

Projection project(const Image& image, Layout layout, const ProjectOptions& options) {
    Projector p(layout, image.width, image.height, options);
    p.addRows(0, image.height, image.rgb.data());
    return p.finish();
}

Projection project(const Image& image, Layout layout, int order, int threads) {
    ProjectOptions options;
    options.order = order;
    options.threads = threads;
    return project(image, layout, options);
}

void clearProjectionCache() { clearTables(); }

}  // namespace probe
