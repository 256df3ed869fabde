// Private to the projection kernels: float lane types (GCC and Clang vector extensions), the
// SH basis written once for double, float and the lanes, and the texel loads of the kernels.
#pragma once

#include <algorithm>
#include <cstring>
#include <vector>

#include "probe/sh.h"

namespace probe::detail {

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
template <typename A>
struct ScalarOf {
    using type = A;
};
template <>
struct ScalarOf<v4f> {
    using type = float;
};
template <>
struct ScalarOf<v8f> {
    using type = float;
};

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
                const A next = (Sc(2 * l - 1) * z * q - Sc(l + m - 1) * qPrev) * Sc(1.0 / (l - m));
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
    R = __builtin_shufflevector(a, bc21, 0, 3, 5, 6);            // a0 a3 b2 c1
    const v4f ab10 = __builtin_shufflevector(a, b, 1, 1, 4, 4);  // a1 a1 b0 b0
    const v4f bc32 = __builtin_shufflevector(b, c, 3, 3, 6, 6);  // b3 b3 c2 c2
    G = __builtin_shufflevector(ab10, bc32, 0, 2, 4, 6);         // a1 b0 b3 c2
    const v4f ab21 = __builtin_shufflevector(a, b, 2, 2, 5, 5);  // a2 a2 b1 b1
    B = __builtin_shufflevector(ab21, c, 0, 2, 4, 7);            // a2 b1 c0 c3
}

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

}  // namespace probe::detail
