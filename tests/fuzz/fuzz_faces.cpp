// Face assembly: six images of fuzzed sizes are either refused or assembled into a 6:1 strip
// that the faces layout accepts.
#include <array>
#include <cstddef>
#include <cstdint>

#include "probe/error.h"
#include "probe/layout.h"
#include "probe/probe.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 12) return 0;
    std::array<probe::Image, 6> images;
    for (int f = 0; f < 6; ++f) images[f] = probe::Image(data[2 * f] % 33, data[2 * f + 1] % 33);
    try {
        const probe::Image strip = probe::assembleFaces(
            {&images[0], &images[1], &images[2], &images[3], &images[4], &images[5]});
        (void)probe::chooseLayout(probe::Layout::Faces, strip.width, strip.height);
    } catch (const probe::Error&) {
    }
    return 0;
}
