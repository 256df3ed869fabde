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
    auto fill = [&](int x0, int j) {
        const int b = j < q.half ? q.side - 1 - j - q.half : j - q.half;
        for (int i = 0; i < q.side; ++i) {
            const int a = i >= q.half ? i - q.half : q.side - 1 - i - q.half;
            if (a < q.extent[b]) out[x0 + i] = q.w[std::size_t(b) * q.quadrant + a];
        }
    };
    if (!isCubeLayout(layout_)) return fill(0, y);
    for (const auto& cell : cells_)
        if (y >= cell.y0 && y < cell.y0 + cell.size) fill(cell.x0, y - cell.y0);
}

}  // namespace probe::detail
