// Projection of a probe onto the SH basis (eq. 1-2 of the paper, as prefilter.c but with
// exact texel solid angles): L_lm = sum over texels of L(texel) Y_lm(dir) dOmega(texel).
// The same pass gathers the statistics of the probe.
//
// How it is fast (docs/performance.md has the measurements):
//  - The geometry of a layout (directions, solid angles) is computed once per (layout, size,
//    solid-angle rule) and cached: equirect separates into a row table and a column table;
//    angular, mirror ball and cube faces keep one quadrant (8-fold symmetry; the exact disc
//    solid angle, slow, is computed for one octant only).
//  - Coefficients are accumulated in a "local" basis in which the geometry separates or is
//    shared by symmetric texels, then mapped to the paper basis by a fixed per-band matrix
//    T[k][k'] = integral Y_k(P l) Y_k'(l) (P: the layout's signed axis permutation).
//    For equirect, Y_k' (local, pole along the image's vertical) = K Q(cos theta) sin^m theta
//    x {cos m phi, sin m phi}: per row, 2 order + 1 column sums per channel; per pixel no trig.
//  - Inner loops are float lanes the compiler vectorises, flushed to double per row (or
//    double lanes, ProjectOptions::precision); rows are summed in fixed chunks of 8 combined
//    in chunk order, so results are bit-identical whatever the thread count.
//  - A row whose float sums overflow (pixels near FLT_MAX) is summed again in double.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string_view>

#include <glm/vec3.hpp>

#include "probe/coefficients.h"
#include "probe/image.h"
#include "probe/layout.h"

namespace probe {

struct ProjectionStats {
    glm::dvec3 min{0.0}, max{0.0};  // over texels that map to a direction
    glm::dvec3 mean{0.0};           // solid-angle weighted: (1/4pi) integral of L
    double solidAngleSum = 0.0;     // self-check: 4 pi for every layout and size
    glm::dvec3 peakDirection{0.0};  // paper frame: the texel of largest luminance
    double peakLuminance = 0.0;     // Rec. 709 luminance of that texel
    std::size_t texels = 0;         // texels that map to a direction
};

struct Projection {
    RadianceSH radiance;  // paper frame
    ProjectionStats stats;
};

enum class SumPrecision {
    Float,   // float lanes flushed to double once per row (default; ~1e-7 relative)
    Double,  // double lanes throughout
};
// The request parameter's words: "float", "double".
constexpr std::string_view precisionName(SumPrecision p) {
    return p == SumPrecision::Double ? "double" : "float";
}
constexpr std::optional<SumPrecision> parsePrecision(std::string_view word) {
    if (word == "float") return SumPrecision::Float;
    if (word == "double") return SumPrecision::Double;
    return std::nullopt;
}
enum class SolidAngleRule {
    Exact,     // the exact solid angle of each texel (default; layout.h)
    Midpoint,  // Jacobian at the texel centre times the texel's area (benchmarks only;
               // with GeometrySource::PerTexel for equirect only, the others stay exact)
};
enum class GeometrySource {
    Tables,       // cached per-layout tables (default)
    PerTexel,     // texelGeometry() and shEvaluate() per texel, in double: the definition,
                  // kept as the slow oracle (very slow for angular and mirror ball)
};

struct ProjectOptions {
    int order = 2;    // 0..kMaxOrder
    int threads = 0;  // 0: one per hardware thread
    SumPrecision precision = SumPrecision::Float;
    SolidAngleRule solidAngles = SolidAngleRule::Exact;
    GeometrySource geometry = GeometrySource::Tables;
    // Float lanes of the kernels: 0 = the widest this CPU runs (8 with AVX2, chosen at
    // run time; PROBE_NO_AVX2=1 in the environment vetoes it), or 4 (SSE2, any x86-64).
    // Lane counts group the sums differently: results agree to ~1e-7, not bit for bit.
    int lanes = 0;
};

// `order` in 0..kMaxOrder. The image must have a shape the layout accepts (chooseLayout).
// Rows are summed in fixed chunks combined in order, so the result is bit-identical whatever
// `threads` is (0: one per hardware thread).
Projection project(const Image& image, Layout layout, int order, int threads = 0);
Projection project(const Image& image, Layout layout, const ProjectOptions& options);

// Rows per chunk of the sums: chunks are summed apart and combined in order.
constexpr int kProjectorChunkRows = 8;

// Streaming projection: rows arrive top to bottom in blocks (a decoder's scanlines or tile
// rows); memory is the layout's tables plus a few hundred bytes per 8 rows. The result is
// bit-identical to project() of the whole image with the same options.
class Projector {
public:
    Projector(Layout layout, int width, int height, const ProjectOptions& options);
    ~Projector();
    Projector(Projector&&) noexcept;
    Projector& operator=(Projector&&) noexcept;

    // Rows y0 .. y0 + count - 1, 3 floats per texel, row-major. y0 must be the next row.
    void addRows(int y0, int count, const float* rgb);
    // Rows y0 .. y0 + count - 1 of whole chunks (y0 and count multiples of kProjectorChunkRows,
    // or the block ends the image), summed on the calling thread: blocks may come in any order
    // and from several threads at once, each row once (row-block decoders). Not mixed with
    // addRows. The result is the same bits as addRows of the same rows.
    void addBlock(int y0, int count, const float* rgb);
    int nextRow() const;
    // After all rows. Throws Error(Internal) if rows are missing.
    Projection finish();

private:
    struct State;
    std::unique_ptr<State> state_;
};

// Drops the cached layout tables (benchmarks measure cold and warm calls).
void clearProjectionCache();

}  // namespace probe
