// Internal to core: random access to a probe's rows, for the steps after the analysis's first
// pass that need texels (the sun's region, the model choice's cut blocks): the rows of an
// image already decoded, or rows a source decodes again on demand (block_analysis.cpp).
#pragma once

#include "probe/image.h"

namespace probe::detail {

class TexelRows {
  public:
    virtual ~TexelRows() = default;
    // Row y, 3 floats per texel; valid until the object is gone.
    virtual const float* row(int y) = 0;
};

// The rows of an image already decoded.
class ImageRows final : public TexelRows {
  public:
    explicit ImageRows(const Image& image) : image_(image) {}
    const float* row(int y) override { return image_.row(y); }

  private:
    const Image& image_;
};

}  // namespace probe::detail
