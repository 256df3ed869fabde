// Projector (projection.h): rows added in blocks of any height give the coefficients of the
// whole image, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "probe/projection.h"
#include "projection_cases.h"

namespace {

using namespace probe;
using probe_test::describe;
using probe_test::LayoutCase;
using probe_test::noiseImage;
using probe_test::sweptShapes;

TEST(Projector, StreamingRowsInAnyBlocksIsBitIdentical) {
    for (const LayoutCase& s : sweptShapes()) {
        const Image im = noiseImage(s.width, s.height, 5);
        const Projection whole = project(im, s.layout, 2);
        for (int block : {1, 3, 8, 13}) {
            Projector p(s.layout, s.width, s.height, {});
            for (int y = 0; y < s.height; y += block)
                p.addRows(y, std::min(block, s.height - y), im.row(y));
            const Projection streamed = p.finish();
            EXPECT_EQ(0, std::memcmp(whole.radiance.L.data(), streamed.radiance.L.data(),
                                     sizeof(glm::dvec3) * 9))
                << describe(s) << " block " << block;
        }
    }
}

}  // namespace
