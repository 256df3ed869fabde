// `model=auto&max_error=E`: model only what a scene needs. The candidates, smallest first, are
// order 1 (4 coefficients per channel), order 2 (9) and order 2 plus the extracted sun (the
// residual's 9 and a directional light, sun.h); the answer is the first whose irradiance error
// is within E.
//
//  - The error of a model: per channel c of R, G, B,
//        err_c = max_n |E_model,c(n) - E_ref,c(n)| / mean_n E_ref,c(n)
//    over kModelErrorNormals Fibonacci normals, and the figure is the worst channel,
//    max_c err_c (venice_sunset_1k's order 2: 6.0% in red, 3.4% in luminance). That many
//    normals keep the maximum stable: on the real probes tested it moves by under 0.003 from
//    4096 to 16384 normals (by up to 0.004 from 1024 to 4096).
//  - The reference E_ref (IrradianceReference): the brute force sum L omega max(0, n.d) over
//    coarse blocks of texels, each block kept per channel as the vector V_c = sum L_c omega d
//    of its texels: for a normal whose horizon does not cut the block, n.V_c is exactly the
//    block's share of the full-resolution sum. Only blocks that straddle the horizon err, by
//    at most their energy times their angular radius, so a block holding more than
//    kReferenceSplitShare of a channel's energy (a sun) is cut into quarters, and those again,
//    until each piece's share times its size is within that bound (down to single texels,
//    which are exact). Blocks are about kReferenceAcross to an image's width (a 1024x512
//    equirect: 8x8 texels, a 128x64 grid; cube faces 32 across); the tests hold the reference
//    within kReferenceBound of the full-resolution brute force (worst channel, relative to its
//    mean) on 12 real probes and synthetic skies with and without a sun in six layouts.
//  - No candidate within E: the most accurate one is chosen (the smaller on a tie) and
//    `met` is false.
//  - The sun candidate exists only when the sun detector finds a dominant light (sun.h);
//    otherwise it is unavailable, with the detector's reason, and never chosen.
#pragma once

#include <array>
#include <functional>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "probe/image.h"
#include "probe/layout.h"

namespace probe {

constexpr int kModelErrorNormals = 4096;
constexpr int kReferenceAcross = 128;  // equirect and disc layouts; cube faces: a quarter
constexpr double kReferenceSplitShare = 1e-3;
constexpr int kClusterBlocks = 8;  // a cluster: 8 x 8 blocks, in parts of 2 x 2
constexpr int kPartBlocks = 2;
constexpr double kReferenceBound = 1e-3;  // what the tests hold the reference to

namespace detail {
class ReferenceBlocks;  // core's row-block pass of the block sums (reference_blocks.h)
class TexelRows;        // the texels of the cut blocks, read on demand

// One term of the reference: per channel, weight w and unit direction u; its share of E_c(n)
// is w_c max(0, n.u_c) (w_c < 0 for a block whose net radiance is negative).
struct ReferenceTerm {
    std::array<glm::dvec3, 3> u;
    glm::dvec3 w;
};
}  // namespace detail

// The probe's irradiance per channel by brute force over blocks (see above). layout Faces is
// read as the strip it is assembled into.
class IrradianceReference {
  public:
    IrradianceReference(const Image& image, Layout layout);
    // From the block sums of the analysis's first pass, the cut blocks' texels from `rows`.
    IrradianceReference(detail::ReferenceBlocks&& sums, detail::TexelRows& rows);
    // E(n) (R, G, B) at a unit normal n, in the paper frame.
    glm::dvec3 at(glm::dvec3 n) const;
    // At each normal, on `threads` threads (0: one per hardware thread).
    std::vector<glm::dvec3> at(const std::vector<glm::dvec3>& normals, int threads = 0) const;

    int factor() const { return factor_; }  // a block is factor x factor texels
    int blocksAcross() const { return across_; }
    int blocksDown() const { return down_; }
    int splitBlocks() const { return splitBlocks_; }  // cut into smaller pieces
    int terms() const { return int(terms_[0].size()); }

  private:
    using Term = detail::ReferenceTerm;
    // The terms of kClusterBlocks x kClusterBlocks neighbouring blocks, in parts of
    // kPartBlocks x kPartBlocks. Where a normal's horizon misses the cone around `centre` that
    // holds every u, a cluster's (or part's) share is exactly n.sumWU_c (all facing) or 0
    // (none): only the parts the horizon cuts are summed term by term (the same sum, a small
    // part of the work).
    struct Cluster {
        std::size_t begin = 0, end = 0;          // into the term arrays
        std::size_t partBegin = 0, partEnd = 0;  // into parts_ (a cluster's)
        std::array<glm::dvec3, 3> sumWU{};
        glm::dvec3 centre{0.0};
        double sinSpread = 2.0;  // sin of the cone's half-angle; > 1: no cone (always summed)
    };
    enum class Side { Facing, Away, Cut };
    static Side side(const Cluster& k, glm::dvec3 n);
    void addClusters(std::vector<std::vector<Term>>& byPart, int partsAcross, int partsDown);
    void finishCone(Cluster& k) const;
    void sumTerms(const Cluster& k, glm::dvec3 n, double* e) const;

    std::vector<Cluster> clusters_, parts_;
    std::array<std::vector<double>, 12> terms_;  // per channel: ux, uy, uz, w
    int factor_ = 1, across_ = 0, down_ = 0, splitBlocks_ = 0;
};

// The full-resolution brute force E(n) = sum L omega max(0, n.d) over every texel (the oracle
// the reference is held to; slow: texels x normals).
std::vector<glm::dvec3> bruteForceIrradiance(const Image& image, Layout layout,
                                             const std::vector<glm::dvec3>& normals);

// The normals of the model's error (paper frame).
const std::vector<glm::dvec3>& modelErrorNormals();

struct ChannelError {
    glm::dvec3 byChannel{0.0};  // err_c, R G B
    double worst = 0.0;         // max of byChannel
};

// The error of a model's E(n) (paper-frame normals) against the reference values at them.
ChannelError channelError(const std::vector<glm::dvec3>& reference,
                          const std::vector<glm::dvec3>& normals,
                          const std::function<glm::dvec3(glm::dvec3)>& model);

struct ModelCandidate {
    int order = 2;
    bool sun = false;
    bool available = true;  // false: the sun candidate of a probe without a dominant light
    std::string reason;     // why unavailable
    ChannelError error;
};

struct ModelChoice {
    double maxError = 0.0;
    std::vector<ModelCandidate> candidates;  // order 1, order 2, order 2 + sun
    int chosen = 0;                          // index into candidates
    bool met = false;                        // chosen.error.worst <= maxError
    int normals = 0;
    int referenceFactor = 1, referenceWidth = 0, referenceHeight = 0, referenceSplitBlocks = 0;
    double millis = 0.0;
};

// The first available candidate whose error is <= maxError, else the most accurate available
// one (the first on a tie); fills chosen and met.
void chooseModel(ModelChoice& choice);

}  // namespace probe
