// Radiance RGBE reading (radiance.h): the header, the scanline scan and the row decoder.
#include "radiance.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>

namespace probe::detail {

namespace {

// Longer lines, bytes outside printable ASCII, or more lines than this: OpenImageIO's reader
// splits long lines (a fixed fgets buffer), so such headers are left to it.
constexpr std::size_t kMaxHeaderLine = 100;
constexpr int kMaxHeaderLines = 64;
constexpr int kMaxSide = 1 << 30;

// Line [at, end of line), without the '\n'; nullopt if no '\n' or the line is not plain text.
std::optional<std::string_view> headerLine(std::span<const std::uint8_t> b, std::size_t& at) {
    const std::size_t start = at;
    while (at < b.size() && b[at] != '\n') {
        if (at - start >= kMaxHeaderLine || b[at] < 0x20 || b[at] > 0x7e) return std::nullopt;
        ++at;
    }
    if (at >= b.size()) return std::nullopt;
    const std::string_view line(reinterpret_cast<const char*>(b.data()) + start, at - start);
    ++at;  // the '\n'
    return line;
}

// A decimal without sign or spaces, 1 .. kMaxSide.
std::optional<int> positive(std::string_view s) {
    if (s.empty() || s.size() > 10) return std::nullopt;
    long long v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return std::nullopt;
        v = v * 10 + (c - '0');
    }
    if (v < 1 || v > kMaxSide) return std::nullopt;
    return int(v);
}

// "-Y H +X W": rows top to bottom, columns left to right (the only orientation taken here).
std::optional<RadianceHeader> resolution(std::string_view line) {
    if (!line.starts_with("-Y ")) return std::nullopt;
    line.remove_prefix(3);
    const std::size_t x = line.find(" +X ");
    if (x == std::string_view::npos) return std::nullopt;
    const auto h = positive(line.substr(0, x)), w = positive(line.substr(x + 4));
    if (!h || !w) return std::nullopt;
    RadianceHeader header;
    header.width = *w;
    header.height = *h;
    return header;
}

// The factor of rgbe2float for e > 0 (0 for e = 0): 2^(e - 136) as OpenImageIO's reader has it,
// a table of the powers written with 8 significant digits and read back as float. That is the
// power of two itself but for e = 40, 223 and 226, where it is one ulp below.
const std::array<float, 256>& exponentTable() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int e = 1; e < 256; ++e) {
            char digits[32];
            const auto printed =
                std::to_chars(digits, digits + sizeof digits, std::ldexp(1.0f, e - 136),
                              std::chars_format::general, 8);
            std::from_chars(digits, printed.ptr, t[std::size_t(e)]);
        }
        return t;
    }();
    return table;
}

bool looksRle(const std::uint8_t* p, int width) {
    return p[0] == 2 && p[1] == 2 && (p[2] & 0x80) == 0 && width >= 8 && width <= 0x7fff;
}

// The four channel planes of one RLE scanline at `at`; the new offset, or 0 if a run is bad.
std::size_t skipRleScanline(std::span<const std::uint8_t> b, std::size_t at, int width) {
    if (b.size() - at < 4 || !looksRle(&b[at], width)) return 0;
    if (((int(b[at + 2]) << 8) | b[at + 3]) != width) return 0;
    at += 4;
    for (int c = 0; c < 4; ++c) {
        for (int x = 0; x < width;) {
            if (at >= b.size()) return 0;
            int count = b[at++];
            if (count > 128) {
                count -= 128;
                if (count > width - x || at >= b.size()) return 0;
                at += 1;
            } else {
                if (count == 0 || count > width - x || b.size() - at < std::size_t(count)) return 0;
                at += std::size_t(count);
            }
            x += count;
        }
    }
    return at;
}

// A flat scanline at `at`: the new offset, or 0 when it is short, could be read as an RLE
// scanline, or holds an old-style run marker (1, 1, 1, n), which readers disagree on.
std::size_t skipFlatScanline(std::span<const std::uint8_t> b, std::size_t at, int width) {
    const std::size_t bytes = std::size_t(4) * width;
    if (b.size() - at < bytes || looksRle(&b[at], width)) return 0;
    for (std::size_t i = at; i < at + bytes; i += 4)
        if (b[i] == 1 && b[i + 1] == 1 && b[i + 2] == 1) return 0;
    return at + bytes;
}

void rgbeToFloat(const std::uint8_t* r, const std::uint8_t* g, const std::uint8_t* bl,
                 const std::uint8_t* e, std::size_t stride, int width, float* out) {
    const std::array<float, 256>& f = exponentTable();
    for (int x = 0; x < width; ++x) {
        const std::size_t i = std::size_t(x) * stride;
        const float s = f[e[i]];
        out[3 * x + 0] = float(r[i]) * s;
        out[3 * x + 1] = float(g[i]) * s;
        out[3 * x + 2] = float(bl[i]) * s;
    }
}

// One scanned RLE scanline into planes (r, g, b, e: `width` bytes each).
void expandRle(const std::uint8_t* p, int width, std::uint8_t* planes) {
    p += 4;
    for (int c = 0; c < 4; ++c) {
        std::uint8_t* out = planes + std::size_t(c) * width;
        for (int x = 0; x < width;) {
            int count = *p++;
            if (count > 128) {
                count -= 128;
                std::memset(out + x, *p++, std::size_t(count));
            } else {
                std::memcpy(out + x, p, std::size_t(count));
                p += count;
            }
            x += count;
        }
    }
}

}  // namespace

std::optional<RadianceHeader> readRadianceHeader(std::span<const std::uint8_t> b) {
    if (b.size() < 2 || b[0] != '#' || b[1] != '?') return std::nullopt;
    std::size_t at = 0;
    bool format = false;  // OpenImageIO's reader requires the FORMAT line
    for (int n = 0;; ++n) {
        const auto line = headerLine(b, at);
        if (!line || n > kMaxHeaderLines) return std::nullopt;
        if (n > 0 && line->empty()) break;  // the blank line that ends the header
        if (line->starts_with("FORMAT=")) {
            if (*line != "FORMAT=32-bit_rle_rgbe" || format) return std::nullopt;
            format = true;
        }
    }
    if (!format) return std::nullopt;
    const auto line = headerLine(b, at);
    if (!line) return std::nullopt;
    auto header = resolution(*line);
    if (header) header->dataStart = at;
    return header;
}

std::optional<RadianceScan> scanRadiance(std::span<const std::uint8_t> b,
                                         const RadianceHeader& header) {
    RadianceScan scan;
    scan.header = header;
    const int w = header.width, h = header.height;
    std::size_t at = header.dataStart;
    scan.rle = b.size() - at >= 4 && looksRle(&b[at], w);
    scan.offsets.resize(std::size_t(h) + 1);
    for (int y = 0; y < h; ++y) {
        scan.offsets[y] = at;
        at = scan.rle ? skipRleScanline(b, at, w) : skipFlatScanline(b, at, w);
        if (at == 0) return std::nullopt;
    }
    scan.offsets[h] = at;
    return scan;
}

void decodeRadianceRows(std::span<const std::uint8_t> b, const RadianceScan& scan, int y0,
                        int count, float* rgb, std::vector<std::uint8_t>& planes) {
    const int w = scan.header.width;
    if (scan.rle && planes.size() < std::size_t(4) * w) planes.resize(std::size_t(4) * w);
    for (int y = y0; y < y0 + count; ++y) {
        const std::uint8_t* p = &b[scan.offsets[y]];
        float* out = rgb + std::size_t(y - y0) * 3 * w;
        if (scan.rle) {
            expandRle(p, w, planes.data());
            const std::uint8_t* q = planes.data();
            rgbeToFloat(q, q + w, q + 2 * w, q + 3 * w, 1, w, out);
        } else {
            rgbeToFloat(p, p + 1, p + 2, p + 3, 4, w, out);
        }
    }
}

}  // namespace probe::detail
