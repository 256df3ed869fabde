// Private to the projection: the sums of one chunk of rows in the local bases, and the row
// projector that adds one image row into them (the layout's tables and kernels). Chunks are
// filled independently and combined in chunk order (projector.cpp), so the result does not
// depend on which thread summed which chunk.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "probe/projection.h"
#include "projection_kernels.h"
#include "projection_tables.h"

namespace probe::detail {

constexpr int kRowsPerChunk = kProjectorChunkRows;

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

struct RowProjector {
    RowProjector(Layout layout, int width, int height, const ProjectOptions& options);

    Layout layout;
    int w = 0, h = 0;
    ProjectOptions options;
    int K = 0;     // coefficients
    int sets = 1;  // local sums per chunk
    std::shared_ptr<const EquirectTables> equirect;
    std::shared_ptr<const QuadrantTables> quadrant;
    std::vector<CubeCell> cells;
    std::vector<std::vector<double>> cellTransforms;  // per cell, GeometrySource::PerTexel only
    RowKernels kernels;

    bool perTexel() const { return options.geometry == GeometrySource::PerTexel; }
    bool isCube() const {
        return layout == Layout::Cross || layout == Layout::Strip || layout == Layout::Faces;
    }
    // The local bases of the sets and their maps to the paper basis (projection_tables.h).
    std::vector<LocalBasisGroup> basisGroups() const;

    // Row y (3 w floats) into the sums of its chunk.
    void processRow(int y, const float* px, ChunkSums& s) const;

  private:
    void equirectRow(int y, const float* px, ChunkSums& s) const;
    void segment(int y, int x0, int count, int b, bool left, int set, const float* px,
                 ChunkSums& s) const;
    void halves(int y, int x0, int end, int b, int set, const float* px, ChunkSums& s) const;
    void perTexelRow(int y, const float* px, ChunkSums& s) const;
    void texelIntegral(int x, int y, double* Yint) const;
    void finishRange(int y, int x0, int n, const float* px, const RowRange& r, ChunkSums& s) const;
};

}  // namespace probe::detail
