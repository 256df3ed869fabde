// Exact texel solid angles row by row (row_solid_angles.h).
#include "row_solid_angles.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace probe::detail {

using std::numbers::pi;

RowSolidAngles::RowSolidAngles(Layout layout, int w, int h) : layout_(layout), w_(w), h_(h) {
    if (layout == Layout::Equirect) return;
    if (isCubeLayout(layout)) {
        cells_ = cubeCells(layout, w, h);
        quadrant_ = quadrantTables(Layout::Cross, cells_[0].size, SolidAngleRule::Exact, -1,
                                   SumPrecision::Float);
    } else {
        quadrant_ = quadrantTables(layout, w, SolidAngleRule::Exact, -1, SumPrecision::Float);
    }
}

double RowSolidAngles::equirectRow(int y) const {
    const double theta = pi * (y + 0.5) / h_;
    return (2 * pi / w_) * 2 * std::sin(theta) * std::sin(0.5 * pi / h_);
}

void RowSolidAngles::row(int y, double* out) const {
    if (layout_ == Layout::Equirect) {
        std::fill(out, out + w_, equirectRow(y));
        return;
    }
    std::fill(out, out + w_, 0.0);
    const QuadrantTables& q = *quadrant_;
    // The tables hold one quarter of the disc (or face): row b, column a from the centre.
    // Column i of the row is the quadrant's column a = i - half on the right (i >= half) and
    // a = side - 1 - half - i on the left; texels a >= extent[b] see nothing (0).
    auto fill = [&](int x0, int j) {
        const int b = j < q.half ? q.side - 1 - j - q.half : j - q.half;
        const float* w = q.w.data() + std::size_t(b) * q.quadrant;
        const int end = std::min(q.extent[b], q.quadrant);
        double* right = out + x0 + q.half;
        for (int a = 0; a < end; ++a) right[a] = w[a];
        double* left = out + x0 + q.side - 1 - q.half;  // a at left[-a]
        for (int a = q.odd; a < end; ++a) left[-a] = w[a];
    };
    if (!isCubeLayout(layout_)) return fill(0, y);
    for (const auto& cell : cells_)
        if (y >= cell.y0 && y < cell.y0 + cell.size) fill(cell.x0, y - cell.y0);
}

}  // namespace probe::detail
