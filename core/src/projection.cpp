// Eq. 1-2: L_lm = sum_texels L(texel) Y_lm(dir) dOmega, in double, over fixed chunks of rows.
#include "probe/projection.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "probe/error.h"
#include "probe/sh.h"

namespace probe {

namespace {

constexpr int kRowsPerChunk = 8;

// Directions and solid angles of one row of texels.
struct RowGeometry {
    std::vector<glm::dvec3> direction;
    std::vector<double> solidAngle;
};

// Equirect separates: a row table (theta) and a column table (phi).
struct EquirectTables {
    std::vector<double> cosTheta, sinTheta, rowOmega, cosPhi, sinPhi;
};

EquirectTables equirectTables(int w, int h) {
    EquirectTables t;
    for (int y = 0; y < h; ++y) {
        const TexelGeometry g = texelGeometry(Layout::Equirect, w, h, 0, y);
        const double sinTheta = std::sqrt(std::max(0.0, 1.0 - g.direction.y * g.direction.y));
        t.cosTheta.push_back(g.direction.y);
        t.sinTheta.push_back(sinTheta);
        t.rowOmega.push_back(g.solidAngle);
    }
    for (int x = 0; x < w; ++x) {
        const double phi = 2 * std::numbers::pi * (x + 0.5) / w - std::numbers::pi;
        t.cosPhi.push_back(std::cos(phi));
        t.sinPhi.push_back(std::sin(phi));
    }
    return t;
}

void fillRow(Layout layout, int w, int h, int y, const EquirectTables* eq, RowGeometry& row) {
    row.direction.resize(w);
    row.solidAngle.resize(w);
    if (eq) {
        for (int x = 0; x < w; ++x) {
            const double st = eq->sinTheta[y];
            row.direction[x] = {-eq->cosPhi[x] * st, eq->cosTheta[y], eq->sinPhi[x] * st};
            row.solidAngle[x] = eq->rowOmega[y];
        }
        return;
    }
    const bool disc = layout == Layout::Angular || layout == Layout::MirrorBall;
    for (int x = 0; x < w; ++x) {
        if (disc && x >= (w + 1) / 2) {
            // Mirror symmetry of the disc about its vertical axis: same solid angle, x negated.
            const int mx = w - 1 - x;
            row.solidAngle[x] = row.solidAngle[mx];
            const glm::dvec3 d = row.direction[mx];
            row.direction[x] = {-d.x, d.y, d.z};
            continue;
        }
        const TexelGeometry g = texelGeometry(layout, w, h, x, y);
        row.direction[x] = g.direction;
        row.solidAngle[x] = g.solidAngle;
    }
}

struct ChunkSums {
    double L[kMaxCoefficients][3] = {};
    double weightedRadiance[3] = {};
    double solidAngle = 0.0;
    double min[3] = {INFINITY, INFINITY, INFINITY};
    double max[3] = {-INFINITY, -INFINITY, -INFINITY};
    double peakLuminance = -INFINITY;
    glm::dvec3 peakDirection{0.0};
    std::size_t texels = 0;
};

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

void accumulateRow(const Image& image, int y, const RowGeometry& row, int order, ChunkSums& s) {
    const int n = coefficientCount(order);
    double Y[kMaxCoefficients];
    const float* pixels = image.row(y);
    for (int x = 0; x < image.width; ++x) {
        const double omega = row.solidAngle[x];
        if (omega <= 0.0) continue;
        const float* p = pixels + 3 * x;
        shEvaluate(order, row.direction[x], Y);
        const double r = p[0] * omega, g = p[1] * omega, b = p[2] * omega;
        for (int k = 0; k < n; ++k) {
            s.L[k][0] += r * Y[k];
            s.L[k][1] += g * Y[k];
            s.L[k][2] += b * Y[k];
        }
        s.weightedRadiance[0] += r;
        s.weightedRadiance[1] += g;
        s.weightedRadiance[2] += b;
        s.solidAngle += omega;
        for (int c = 0; c < 3; ++c) {
            s.min[c] = std::min(s.min[c], double(p[c]));
            s.max[c] = std::max(s.max[c], double(p[c]));
        }
        const double lum = luminance(p);
        if (lum > s.peakLuminance) {
            s.peakLuminance = lum;
            s.peakDirection = row.direction[x];
        }
        ++s.texels;
    }
}

// Combines chunk sums in chunk order: the same order whatever the thread count.
void combine(ChunkSums& into, const ChunkSums& s) {
    for (int k = 0; k < kMaxCoefficients; ++k)
        for (int c = 0; c < 3; ++c) into.L[k][c] += s.L[k][c];
    for (int c = 0; c < 3; ++c) {
        into.weightedRadiance[c] += s.weightedRadiance[c];
        into.min[c] = std::min(into.min[c], s.min[c]);
        into.max[c] = std::max(into.max[c], s.max[c]);
    }
    into.solidAngle += s.solidAngle;
    if (s.peakLuminance > into.peakLuminance) {
        into.peakLuminance = s.peakLuminance;
        into.peakDirection = s.peakDirection;
    }
    into.texels += s.texels;
}

}  // namespace

Projection project(const Image& image, Layout layout, int order, int threads) {
    if (order < 0 || order > kMaxOrder)
        throw Error(ErrorKind::BadParameter, "bad_parameter",
                    "order must be 0.." + std::to_string(kMaxOrder));
    (void)chooseLayout(layout, image.width, image.height);  // shape check
    const int w = image.width, h = image.height;
    EquirectTables eq;
    if (layout == Layout::Equirect) eq = equirectTables(w, h);
    const EquirectTables* eqp = layout == Layout::Equirect ? &eq : nullptr;

    const int chunks = (h + kRowsPerChunk - 1) / kRowsPerChunk;
    std::vector<ChunkSums> sums(chunks);
    std::atomic<int> next{0};
    auto worker = [&] {
        RowGeometry row;
        for (int c = next++; c < chunks; c = next++) {
            for (int y = c * kRowsPerChunk; y < std::min(h, (c + 1) * kRowsPerChunk); ++y) {
                fillRow(layout, w, h, y, eqp, row);
                accumulateRow(image, y, row, order, sums[c]);
            }
        }
    };
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, chunks);
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();

    ChunkSums total;
    for (const ChunkSums& s : sums) combine(total, s);

    Projection out{RadianceSH(order), {}};
    for (int k = 0; k < coefficientCount(order); ++k)
        out.radiance.L[k] = {total.L[k][0], total.L[k][1], total.L[k][2]};
    ProjectionStats& st = out.stats;
    st.solidAngleSum = total.solidAngle;
    st.texels = total.texels;
    if (total.texels > 0) {
        st.min = {total.min[0], total.min[1], total.min[2]};
        st.max = {total.max[0], total.max[1], total.max[2]};
        const double inv = 1.0 / total.solidAngle;
        st.mean = {total.weightedRadiance[0] * inv, total.weightedRadiance[1] * inv,
                   total.weightedRadiance[2] * inv};
        st.peakLuminance = total.peakLuminance;
        st.peakDirection = total.peakDirection;
    }
    return out;
}

}  // namespace probe
