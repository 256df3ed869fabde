#include "probe/coefficients.h"

namespace probe {

// Under x -> -x, (x + i y)^m -> (-1)^m conj((x + i y)^m): the cosine terms (m > 0) change sign
// by (-1)^m, the sine terms (m < 0) by (-1)^(|m|+1); m = 0 terms are even in x.
static double mirrorXSign(int m) {
    if (m == 0) return 1.0;
    const bool odd = (m > 0 ? m : -m) % 2 == 1;
    return (m > 0) == odd ? -1.0 : 1.0;
}

RadianceSH toFrame(const RadianceSH& paper, Frame frame) {
    RadianceSH out = paper;
    if (frame == Frame::Paper) return out;
    for (int l = 0; l <= paper.order; ++l)
        for (int m = -l; m <= l; ++m) out.L[shIndex(l, m)] *= mirrorXSign(m);
    return out;
}

}  // namespace probe
