// Internal to core: the exact solid angles of an image's texels, row by row, from the
// projection's tables (projection_tables.h): the box filter's weights (error_model.h) and the
// model choice's block sums (model_choice.cpp).
#pragma once

#include <memory>
#include <vector>

#include "probe/layout.h"
#include "projection_tables.h"

namespace probe::detail {

// Exact solid angles of row y (0 where a texel sees nothing).
class RowSolidAngles {
  public:
    RowSolidAngles(Layout layout, int w, int h);
    // The row's w solid angles into out.
    void row(int y, double* out) const;
    // Equirect only: the one solid angle of every texel of row y.
    double equirectRow(int y) const;

  private:
    Layout layout_;
    int w_, h_;
    std::vector<CubeCell> cells_;
    std::shared_ptr<const QuadrantTables> quadrant_;
};

}  // namespace probe::detail
