// Layout detection and texel geometry on arbitrary sizes and pixels: every accepted shape
// gives finite solid angles and directions that map back into the image.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "probe/error.h"
#include "probe/layout.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 5) return 0;
    std::uint16_t w, h;
    std::memcpy(&w, data, 2);
    std::memcpy(&h, data + 2, 2);
    const int which = data[4] % 7;  // 6: auto
    std::optional<probe::Layout> requested;
    if (which < 6) requested = probe::Layout(which);
    try {
        const probe::LayoutChoice c = probe::chooseLayout(requested, w % 4096, h % 4096);
        const int W = w % 4096, H = h % 4096;
        for (std::size_t i = 5; i + 4 <= size && i < 5 + 4 * 64; i += 4) {
            std::uint16_t x, y;
            std::memcpy(&x, data + i, 2);
            std::memcpy(&y, data + i + 2, 2);
            const probe::TexelGeometry g = probe::texelGeometry(c.layout, W, H, x % W, y % H);
            if (!std::isfinite(g.solidAngle) || g.solidAngle < 0) __builtin_trap();
            if (g.solidAngle > 0) {
                const glm::dvec2 p = probe::directionToPixel(c.layout, W, H, g.direction);
                if (!(p.x >= -1e-6 && p.x <= W + 1e-6 && p.y >= -1e-6 && p.y <= H + 1e-6))
                    __builtin_trap();
            }
        }
    } catch (const probe::Error&) {
    }
    return 0;
}
