// The irradiance reference, the channel error of a model and the choice (model_choice.h).
#include "probe/model_choice.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <optional>
#include <thread>

#include "probe/error_model.h"
#include "projection_tables.h"
#include "quadrature.h"
#include "reference_blocks.h"
#include "row_blocks.h"
#include "row_solid_angles.h"
#include "texel_rows.h"

namespace probe {

namespace {

using std::numbers::pi;

// The block size: about kReferenceAcross blocks across an equirect or disc image (the last
// row and column of blocks may be narrower); for cube layouts the largest divisor of the face
// size that keeps at least a quarter of that across a face (a block never crosses a face's
// edge, where the image's neighbours are not the sphere's).
int blockFactor(Layout layout, int w, int h) {
    if (!isCubeLayout(layout)) return std::max(1, int(std::lround(double(w) / kReferenceAcross)));
    const int face = cubeFaceSize(layout, w, h);
    int best = 1;
    for (int k = 1; k <= face; ++k)
        if (face % k == 0 && face / k >= kReferenceAcross / 4 && canDownsample(layout, w, h, k))
            best = k;
    return best;
}

// The geometry of one image row: direction (paper frame) and solid angle of each texel.
// Equirect rows share one solid angle and their columns' azimuths (cached); disc solid angles
// come from the projection's exact quadrant tables (RowSolidAngles: texelGeometry integrates
// each one anew); cube layouts ask texelGeometry.
class RowGeometry {
  public:
    RowGeometry(Layout layout, int w, int h) : layout_(layout), w_(w), h_(h), row_(w) {
        if (isDiscLayout(layout)) {
            discAngles_.emplace(layout, w, h);
            omega_.resize(std::size_t(w));
        }
        if (layout != Layout::Equirect) return;
        for (int x = 0; x < w; ++x) {
            const double phi = 2 * pi * (x + 0.5) / w - pi;
            cosPhi_.push_back(std::cos(phi));
            sinPhi_.push_back(std::sin(phi));
        }
    }

    const std::vector<TexelGeometry>& row(int y) {
        if (discAngles_) return discRow(y);
        if (layout_ != Layout::Equirect) {
            for (int x = 0; x < w_; ++x) row_[x] = texelGeometry(layout_, w_, h_, x, y);
            return row_;
        }
        const double theta = pi * (y + 0.5) / h_, st = std::sin(theta), ct = std::cos(theta);
        const double omega = (2 * pi / w_) * 2 * st * std::sin(0.5 * pi / h_);
        // three.js: (cos phi sin theta, cos theta, sin phi sin theta); paper negates x.
        for (int x = 0; x < w_; ++x) row_[x] = {{-cosPhi_[x] * st, ct, sinPhi_[x] * st}, omega};
        return row_;
    }

  private:
    const std::vector<TexelGeometry>& discRow(int y) {
        discAngles_->row(y, omega_.data());
        for (int x = 0; x < w_; ++x)
            row_[x] = omega_[x] > 0
                          ? TexelGeometry{texelDirection(layout_, w_, w_, x, y), omega_[x]}
                          : TexelGeometry{};
        return row_;
    }

    Layout layout_;
    int w_, h_;
    std::vector<TexelGeometry> row_;
    std::vector<double> cosPhi_, sinPhi_;
    std::optional<detail::RowSolidAngles> discAngles_;
    std::vector<double> omega_;  // a disc row's solid angles
};

// A block's sums per channel: V_c = sum L_c omega d, S_c = sum L_c omega, A_c = sum |L_c| omega.
struct BlockSums {
    std::array<glm::dvec3, 3> V{};
    glm::dvec3 S{0.0}, A{0.0};
};

Layout shapeOf(Layout layout) { return layout == Layout::Faces ? Layout::Strip : layout; }

// Whether every channel's absolute energy in `b` is within `share` of the channel's whole.
bool withinShare(const BlockSums& b, glm::dvec3 energy, double share) {
    for (int c = 0; c < 3; ++c)
        if (energy[c] > 0 && b.A[c] > share * energy[c]) return false;
    return true;
}

// One block of k x k texels being cut: its texels' geometry (row-major) and its corner.
struct Piece {
    detail::TexelRows& rows;
    const std::vector<TexelGeometry>& texels;  // rows of `stride` texels
    int x0, y0, stride, k;                     // k: the block size
};

BlockSums sumsOf(const Piece& p, int i0, int j0, int ni, int nj) {
    BlockSums b;
    for (int j = j0; j < j0 + nj; ++j)
        for (int i = i0; i < i0 + ni; ++i) {
            const TexelGeometry& g = p.texels[std::size_t(j) * p.stride + i];
            if (g.solidAngle <= 0) continue;
            const float* L = p.rows.row(p.y0 + j) + 3 * std::size_t(p.x0 + i);
            for (int c = 0; c < 3; ++c) {
                const double Lw = double(L[c]) * g.solidAngle;
                b.V[c] += Lw * g.direction;
                b.S[c] += Lw;
                b.A[c] += std::abs(Lw);
            }
        }
    return b;
}

// A block's term: per channel w = +-|V_c| and u = +-V_c/|V_c|, the sign of its net radiance.
detail::ReferenceTerm termOf(const BlockSums& b) {
    detail::ReferenceTerm t;
    for (int c = 0; c < 3; ++c) {
        const double len = glm::length(b.V[c]);
        const double sign = b.S[c] < 0 ? -1.0 : 1.0;
        t.w[c] = sign * len;
        t.u[c] = len > 0 ? sign * b.V[c] / len : glm::dvec3(0.0, 0.0, 1.0);
    }
    return t;
}

// The ni x nj texels at (i0, j0) of a cut block: one term when their share is within the bound
// scaled by the piece's size (a piece half as wide errs at most half as much per unit of
// energy), a texel's own term when it is one texel, otherwise its quarters.
void splitPiece(const Piece& p, int i0, int j0, int ni, int nj, glm::dvec3 energy,
                std::vector<detail::ReferenceTerm>& out) {
    const BlockSums b = sumsOf(p, i0, j0, ni, nj);
    if (b.A == glm::dvec3(0.0)) return;
    const double scale = double(p.k) / std::max(ni, nj);
    if ((ni == 1 && nj == 1) || withinShare(b, energy, kReferenceSplitShare * scale)) {
        out.push_back(termOf(b));
        return;
    }
    const int hi = (ni + 1) / 2, hj = (nj + 1) / 2;
    splitPiece(p, i0, j0, hi, hj, energy, out);
    if (ni > hi) splitPiece(p, i0 + hi, j0, ni - hi, hj, energy, out);
    if (nj > hj) splitPiece(p, i0, j0 + hj, hi, nj - hj, energy, out);
    if (ni > hi && nj > hj) splitPiece(p, i0 + hi, j0 + hj, ni - hi, nj - hj, energy, out);
}

}  // namespace

namespace detail {

int referenceBlockFactor(Layout layout, int width, int height) {
    return blockFactor(shapeOf(layout), width, height);
}

struct ReferenceBlocks::State {
    Layout layout;
    int w, h, k, across, down;
    std::vector<BlockSums> blocks;
    std::vector<std::unique_ptr<RowGeometry>> geometry;  // per worker, made on first use
};

ReferenceBlocks::ReferenceBlocks(Layout layout, int width, int height, int workers)
    : state(std::make_unique<State>()) {
    State& s = *state;
    s.layout = shapeOf(layout);
    s.w = width;
    s.h = height;
    s.k = blockFactor(s.layout, width, height);
    s.across = (width + s.k - 1) / s.k;
    s.down = (height + s.k - 1) / s.k;
    s.blocks.resize(std::size_t(s.across) * s.down);
    s.geometry.resize(std::size_t(std::max(workers, 1)));
}

ReferenceBlocks::~ReferenceBlocks() = default;
ReferenceBlocks::ReferenceBlocks(ReferenceBlocks&&) noexcept = default;

// Pass 1: every block's sums (each block's texels in row-major order, as the rows come).
void ReferenceBlocks::addBlock(int y0, int count, const float* rgb, int worker) {
    State& s = *state;
    std::unique_ptr<RowGeometry>& geometry = s.geometry[std::size_t(worker)];
    if (!geometry) geometry = std::make_unique<RowGeometry>(s.layout, s.w, s.h);
    for (int y = y0; y < y0 + count; ++y) {
        const std::vector<TexelGeometry>& g = geometry->row(y);
        const float* L = rgb + std::size_t(y - y0) * std::size_t(s.w) * 3;
        BlockSums* blockRow = &s.blocks[std::size_t(y / s.k) * s.across];
        for (int x = 0; x < s.w; ++x) {
            const double omega = g[x].solidAngle;
            if (omega <= 0) continue;
            BlockSums& b = blockRow[x / s.k];
            for (int c = 0; c < 3; ++c) {
                const double Lw = double(L[3 * x + c]) * omega;
                b.V[c] += Lw * g[x].direction;
                b.S[c] += Lw;
                b.A[c] += std::abs(Lw);
            }
        }
    }
}

}  // namespace detail

IrradianceReference::IrradianceReference(const Image& image, Layout layout) {
    detail::ReferenceBlocks blocks(layout, image.width, image.height, 1);
    blocks.addBlock(0, image.height, image.rgb.data(), 0);
    detail::ImageRows rows(image);
    *this = IrradianceReference(std::move(blocks), rows);
}

IrradianceReference::IrradianceReference(detail::ReferenceBlocks&& sums, detail::TexelRows& rows) {
    const detail::ReferenceBlocks::State& s = *sums.state;
    const Layout layout = s.layout;
    const int w = s.w, h = s.h;
    factor_ = s.k;
    const int k = factor_;
    across_ = s.across;
    down_ = s.down;
    const std::vector<BlockSums>& blocks = s.blocks;
    glm::dvec3 energy(0.0);
    for (const BlockSums& b : blocks) energy += b.A;
    // Pass 2: a term per block, grouped by cluster; a block that holds a large share of a
    // channel's energy (its horizon error would be too large) is cut into quarters until each
    // piece's share is within the bound for its size (splitPiece).
    const int partsAcross = (across_ + kPartBlocks - 1) / kPartBlocks;
    const int partsDown = (down_ + kPartBlocks - 1) / kPartBlocks;
    std::vector<std::vector<Term>> byPart(std::size_t(partsAcross) * partsDown);
    std::vector<TexelGeometry> texels;
    for (int by = 0; by < down_; ++by)
        for (int bx = 0; bx < across_; ++bx) {
            const BlockSums& b = blocks[std::size_t(by) * across_ + bx];
            std::vector<Term>& cluster =
                byPart[std::size_t(by / kPartBlocks) * partsAcross + bx / kPartBlocks];
            if (!withinShare(b, energy, kReferenceSplitShare)) {
                ++splitBlocks_;
                const int kx = std::min(k, w - bx * k), ky = std::min(k, h - by * k);
                texels.resize(std::size_t(kx) * ky);
                for (int j = 0; j < ky; ++j)
                    for (int i = 0; i < kx; ++i)
                        texels[std::size_t(j) * kx + i] =
                            texelGeometry(layout, w, h, bx * k + i, by * k + j);
                const Piece piece{rows, texels, bx * k, by * k, kx, k};
                splitPiece(piece, 0, 0, kx, ky, energy, cluster);
            } else if (b.A != glm::dvec3(0.0)) {
                cluster.push_back(termOf(b));
            }
        }
    addClusters(byPart, partsAcross, partsDown);
}

// The parts' terms into the flat arrays, cluster by cluster (a cluster's terms are the
// contiguous run of its parts'), with the sums and cones of both.
void IrradianceReference::addClusters(std::vector<std::vector<Term>>& byPart, int partsAcross,
                                      int partsDown) {
    constexpr int per = kClusterBlocks / kPartBlocks;  // parts across a cluster
    for (int cy = 0; cy < partsDown; cy += per)
        for (int cx = 0; cx < partsAcross; cx += per) {
            Cluster cluster;
            cluster.begin = terms_[0].size();
            cluster.partBegin = parts_.size();
            for (int py = cy; py < std::min(cy + per, partsDown); ++py)
                for (int px = cx; px < std::min(cx + per, partsAcross); ++px) {
                    const std::vector<Term>& terms = byPart[std::size_t(py) * partsAcross + px];
                    if (terms.empty()) continue;
                    Cluster part;
                    part.begin = terms_[0].size();
                    for (const Term& t : terms)
                        for (int c = 0; c < 3; ++c) {
                            terms_[4 * c + 0].push_back(t.u[c].x);
                            terms_[4 * c + 1].push_back(t.u[c].y);
                            terms_[4 * c + 2].push_back(t.u[c].z);
                            terms_[4 * c + 3].push_back(t.w[c]);
                        }
                    part.end = terms_[0].size();
                    finishCone(part);
                    parts_.push_back(part);
                }
            cluster.end = terms_[0].size();
            cluster.partEnd = parts_.size();
            if (cluster.end == cluster.begin) continue;
            finishCone(cluster);
            clusters_.push_back(cluster);
        }
}

// The sums of w u over the terms [begin, end), and the cone around their directions.
void IrradianceReference::finishCone(Cluster& k) const {
    glm::dvec3 centre(0.0);
    const auto u = [&](int c, std::size_t t) {
        return glm::dvec3(terms_[4 * c][t], terms_[4 * c + 1][t], terms_[4 * c + 2][t]);
    };
    for (std::size_t t = k.begin; t < k.end; ++t)
        for (int c = 0; c < 3; ++c) {
            k.sumWU[c] += terms_[4 * c + 3][t] * u(c, t);
            centre += u(c, t);
        }
    const double len = glm::length(centre);
    if (!(len > 0)) return;
    k.centre = centre / len;
    double minCos = 1.0;
    for (std::size_t t = k.begin; t < k.end; ++t)
        for (int c = 0; c < 3; ++c) minCos = std::min(minCos, glm::dot(k.centre, u(c, t)));
    // A cone narrower than a hemisphere (with a margin for round-off) has a horizon test.
    if (minCos > 1e-6) k.sinSpread = std::sqrt(std::max(0.0, 1.0 - minCos * minCos)) + 1e-12;
}

IrradianceReference::Side IrradianceReference::side(const Cluster& k, glm::dvec3 n) {
    if (k.sinSpread > 1.0) return Side::Cut;
    const double d = glm::dot(n, k.centre);
    return d >= k.sinSpread ? Side::Facing : d <= -k.sinSpread ? Side::Away : Side::Cut;
}

void IrradianceReference::sumTerms(const Cluster& k, glm::dvec3 n, double* e) const {
    for (int c = 0; c < 3; ++c) {
        const double* ux = terms_[4 * c].data();
        const double* uy = terms_[4 * c + 1].data();
        const double* uz = terms_[4 * c + 2].data();
        const double* w = terms_[4 * c + 3].data();
        double sum = 0.0;
        for (std::size_t t = k.begin; t < k.end; ++t)
            sum += w[t] * std::max(n.x * ux[t] + n.y * uy[t] + n.z * uz[t], 0.0);
        e[c] += sum;
    }
}

glm::dvec3 IrradianceReference::at(glm::dvec3 n) const {
    double e[3] = {0, 0, 0};
    const auto facing = [&](const Cluster& k) {
        for (int c = 0; c < 3; ++c) e[c] += glm::dot(n, k.sumWU[c]);
    };
    for (const Cluster& k : clusters_) {
        const Side s = side(k, n);
        if (s == Side::Facing) facing(k);
        if (s != Side::Cut) continue;
        for (std::size_t i = k.partBegin; i < k.partEnd; ++i) {
            const Cluster& part = parts_[i];
            const Side ps = side(part, n);
            if (ps == Side::Facing)
                facing(part);
            else if (ps == Side::Cut)
                sumTerms(part, n, e);
        }
    }
    return {e[0], e[1], e[2]};
}

std::vector<glm::dvec3> IrradianceReference::at(const std::vector<glm::dvec3>& normals,
                                                int threads) const {
    std::vector<glm::dvec3> E(normals.size(), glm::dvec3(0.0));
    if (threads <= 0) threads = detail::hardwareThreads();
    threads = std::clamp(threads, 1, std::max(1, int(normals.size() / 256)));
    // Interleaved normals per thread: each thread gets as many of every region of the sphere.
    const auto part = [&](int t) {
        for (std::size_t i = std::size_t(t); i < normals.size(); i += std::size_t(threads))
            E[i] = at(normals[i]);
    };
    std::vector<std::thread> workers;
    for (int t = 1; t < threads; ++t) workers.emplace_back(part, t);
    part(0);
    for (std::thread& w : workers) w.join();
    return E;
}

std::vector<glm::dvec3> bruteForceIrradiance(const Image& image, Layout layout,
                                             const std::vector<glm::dvec3>& normals) {
    layout = shapeOf(layout);
    struct Texel {
        glm::dvec3 d, Lw;
    };
    std::vector<Texel> texels;
    texels.reserve(image.texelCount());
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            const TexelGeometry g = texelGeometry(layout, image.width, image.height, x, y);
            if (g.solidAngle <= 0) continue;
            const float* L = image.texel(x, y);
            texels.push_back({g.direction, glm::dvec3(L[0], L[1], L[2]) * g.solidAngle});
        }
    std::vector<glm::dvec3> E(normals.size(), glm::dvec3(0.0));
    for (std::size_t i = 0; i < normals.size(); ++i)
        for (const Texel& t : texels) E[i] += t.Lw * std::max(glm::dot(normals[i], t.d), 0.0);
    return E;
}

const std::vector<glm::dvec3>& modelErrorNormals() {
    static const std::vector<glm::dvec3> normals = detail::fibonacciSphere(kModelErrorNormals);
    return normals;
}

ChannelError channelError(const std::vector<glm::dvec3>& reference,
                          const std::vector<glm::dvec3>& normals,
                          const std::function<glm::dvec3(glm::dvec3)>& model) {
    glm::dvec3 mean(0.0), worst(0.0);
    for (const glm::dvec3& e : reference) mean += e;
    mean /= double(reference.size());
    for (std::size_t i = 0; i < normals.size(); ++i)
        worst = glm::max(worst, glm::abs(model(normals[i]) - reference[i]));
    ChannelError out;
    for (int c = 0; c < 3; ++c)
        out.byChannel[c] = mean[c] != 0 ? worst[c] / std::abs(mean[c]) : worst[c];
    out.worst = std::max({out.byChannel.x, out.byChannel.y, out.byChannel.z});
    return out;
}

void chooseModel(ModelChoice& choice) {
    int best = -1;
    for (int i = 0; i < int(choice.candidates.size()); ++i) {
        const ModelCandidate& c = choice.candidates[std::size_t(i)];
        if (!c.available) continue;
        if (c.error.worst <= choice.maxError) {
            choice.chosen = i;
            choice.met = true;
            return;
        }
        if (best < 0 || c.error.worst < choice.candidates[std::size_t(best)].error.worst) best = i;
    }
    choice.chosen = std::max(best, 0);
    choice.met = false;
}

}  // namespace probe
