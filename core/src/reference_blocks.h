// Internal to core: the first pass of model=auto's irradiance reference (model_choice.h) fed
// by row blocks: every block's sums. The cut blocks (a sun's) are summed texel by texel after
// the pass, from the rows read again (TexelRows).
#pragma once

#include <memory>

#include "probe/layout.h"

namespace probe::detail {

// The reference's block size (texels a side) for an image of this layout and size.
int referenceBlockFactor(Layout layout, int width, int height);

class ReferenceBlocks {
  public:
    ReferenceBlocks(Layout layout, int width, int height, int workers);
    ~ReferenceBlocks();
    ReferenceBlocks(ReferenceBlocks&&) noexcept;
    // Rows y0 .. y0 + count - 1 of whole rows of blocks (or the block ends the image), from
    // several threads at once (each on its own worker), each row once.
    void addBlock(int y0, int count, const float* rgb, int worker);

    struct State;
    std::unique_ptr<State> state;
};

}  // namespace probe::detail
