#include "rgbe_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace probe_bench {

namespace {

// The shared exponent e of the largest channel and mantissas round(v * 2^(8-e)); a maximum
// that rounds up to 256 moves to the next exponent.
std::array<std::uint8_t, 4> toRgbe(const float* p) {
    const double v = std::max({double(p[0]), double(p[1]), double(p[2])});
    if (!(v > 1e-38)) return {0, 0, 0, 0};
    int e = 0;
    std::frexp(v, &e);  // v = f 2^e, f in [0.5, 1)
    if (std::lround(std::ldexp(v, 8 - e)) > 255) ++e;
    std::array<std::uint8_t, 4> out{};
    for (int c = 0; c < 3; ++c) {
        const long m = std::lround(std::ldexp(std::max(0.0, double(p[c])), 8 - e));
        out[std::size_t(c)] = std::uint8_t(std::clamp(m, 0L, 255L));
    }
    out[3] = std::uint8_t(std::clamp(e + 128, 0, 255));
    return out;
}

// One channel of a scanline: runs of >= 4 equal bytes as (128 + n, byte), the rest as
// literal dumps (n, n bytes), n <= 127 and 128.
void encodeChannel(const std::vector<std::uint8_t>& bytes, std::vector<std::uint8_t>& out) {
    const std::size_t n = bytes.size();
    std::size_t i = 0;
    while (i < n) {
        std::size_t run = 1;
        while (i + run < n && run < 127 && bytes[i + run] == bytes[i]) ++run;
        if (run >= 4) {
            out.push_back(std::uint8_t(128 + run));
            out.push_back(bytes[i]);
            i += run;
            continue;
        }
        // A dump up to the next run of 4 (or 128 bytes).
        std::size_t j = i;
        while (j < n && j - i < 128) {
            std::size_t r = 1;
            while (j + r < n && r < 4 && bytes[j + r] == bytes[j]) ++r;
            if (r >= 4) break;
            ++j;
        }
        out.push_back(std::uint8_t(j - i));
        out.insert(out.end(), bytes.begin() + std::ptrdiff_t(i), bytes.begin() + std::ptrdiff_t(j));
        i = j;
    }
}

}  // namespace

void writeRgbe(const std::string& path, const probe::Image& image) {
    const int w = image.width, h = image.height;
    if (w < 8 || w > 0x7fff)
        throw std::runtime_error("writeRgbe: RLE scanlines need 8..32767 texels");
    std::ofstream out(path, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " << h << " +X " << w << "\n";
    std::vector<std::uint8_t> line;
    std::array<std::vector<std::uint8_t>, 4> channels;
    for (auto& c : channels) c.resize(std::size_t(w));
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const auto rgbe = toRgbe(image.texel(x, y));
            for (std::size_t c = 0; c < 4; ++c) channels[c][std::size_t(x)] = rgbe[c];
        }
        line = {2, 2, std::uint8_t(w >> 8), std::uint8_t(w & 255)};
        for (const auto& c : channels) encodeChannel(c, line);
        out.write(reinterpret_cast<const char*>(line.data()), std::streamsize(line.size()));
    }
    if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace probe_bench
