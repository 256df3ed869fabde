// Private to the projection: the row and segment kernels (eq. 1-2 summed over one row of an
// equirect image or one segment of a quadrant row), chosen once per (order, precision, lanes).
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>

namespace probe::detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr float kInfF = std::numeric_limits<float>::infinity();

struct RowRange {
    float lo[3], hi[3];
    float lumMax;  // float Rec. 709 luminance: a filter; the peak itself is found in double
};

// Texel i of a quadrant segment reads table column `reversed ? aStart - i : i`: its basis
// integral k at B[k * stride + column] (float), or Bd[...] (double; null: B is read).
struct SegmentTable {
    const float* B;
    const double* Bd;
    std::size_t stride;
    bool reversed;
    int aStart;
};

// S[j * 3 + c] = sum over the row's columns of L_c times Fourier mode j (projection_tables.h).
using EquirectFloatKernel = void (*)(const float*, int, const float*, int, double*, RowRange&);
using EquirectDoubleKernel = void (*)(const float*, int, const double*, double*, RowRange&);
using SoaKernel = void (*)(const float*, const SegmentTable&, int, double*, RowRange&);
// Texels a in [a0, a1) of a quadrant row (right-hand texels from the first pointer) and their
// mirror images in x (from the second, read backwards), folded into one sum.
using PairKernel = void (*)(const float*, const float*, const SegmentTable&, int, int, double*,
                            RowRange&);

struct RowKernels {
    EquirectFloatKernel eqFloat = nullptr;
    EquirectDoubleKernel eqDouble = nullptr;
    SoaKernel soaF = nullptr, soaD = nullptr;
    PairKernel pairF = nullptr;
};

// The kernels of `order` (0..kMaxOrder); `lanes` as ProjectOptions::lanes (0: 8 lanes where
// the CPU has AVX2, 4: SSE2).
RowKernels rowKernels(int order, int lanes);

inline double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

inline bool allFinite(const double* v, int n) {
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

}  // namespace probe::detail
