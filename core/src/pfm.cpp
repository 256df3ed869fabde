// PFM read from memory (pfm.h).
#include "pfm.h"

#include <bit>
#include <charconv>
#include <cstring>

#include "image_input.h"

namespace probe::detail {

namespace {

bool isBlank(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

// A field of the header: the bytes up to the next blank, after skipping blanks (at least one).
struct HeaderCursor {
    std::span<const std::uint8_t> b;
    std::size_t at = 2;

    bool blanks() {
        const std::size_t start = at;
        while (at < b.size() && isBlank(b[at])) ++at;
        return at > start;
    }
    std::string_view field() {
        const std::size_t start = at;
        while (at < b.size() && at - start < 32 && !isBlank(b[at])) ++at;
        return {reinterpret_cast<const char*>(b.data()) + start, at - start};
    }
};

std::optional<int> dimension(std::string_view s) {
    int v = 0;
    if (s.empty() || s.size() > 9) return std::nullopt;
    for (char c : s)
        if (c < '0' || c > '9') return std::nullopt;
    std::from_chars(s.data(), s.data() + s.size(), v);
    if (v <= 0) return std::nullopt;
    return v;
}

}  // namespace

std::optional<PfmHeader> readPfmHeader(std::span<const std::uint8_t> b) {
    if (b.size() < 3 || b[0] != 'P' || (b[1] != 'F' && b[1] != 'f')) return std::nullopt;
    PfmHeader h;
    h.channels = b[1] == 'F' ? 3 : 1;
    HeaderCursor c{b};
    if (!c.blanks()) return std::nullopt;
    const std::optional<int> w = dimension(c.field());
    if (!w || !c.blanks()) return std::nullopt;
    const std::optional<int> height = dimension(c.field());
    if (!height || !c.blanks()) return std::nullopt;
    const std::string_view scaleText = c.field();
    double scale = 0;
    const auto [end, ec] =
        std::from_chars(scaleText.data(), scaleText.data() + scaleText.size(), scale);
    if (ec != std::errc() || end != scaleText.data() + scaleText.size()) return std::nullopt;
    if (scale != 1.0 && scale != -1.0) return std::nullopt;
    if (c.at >= b.size() || !isBlank(b[c.at])) return std::nullopt;
    h.width = *w;
    h.height = *height;
    h.bigEndian = scale > 0;
    h.dataStart = c.at + 1;
    return h;
}

std::optional<PfmHeader> takePfm(std::span<const std::uint8_t> bytes, const DecodeLimits& limits) {
    const std::optional<PfmHeader> h = readPfmHeader(bytes);
    if (!h) return std::nullopt;
    checkLimits(std::uint64_t(h->width), std::uint64_t(h->height), limits);
    if (bytes.size() - h->dataStart != h->dataBytes()) return std::nullopt;
    return h;
}

RowBlockSource pfmRowBlocks(std::span<const std::uint8_t> bytes, const PfmHeader& header) {
    RowBlockSource source;
    source.width = header.width;
    source.height = header.height;
    source.header = {header.width, header.height, header.channels, "pnm"};
    const bool swap = header.bigEndian != (std::endian::native == std::endian::big);
    source.rows = [bytes, header, swap](int, int y0, int count, float* rgb, RowScratch&) {
        const std::size_t w = std::size_t(header.width), channels = std::size_t(header.channels);
        const std::size_t rowBytes = w * channels * 4;
        for (int y = y0; y < y0 + count; ++y) {
            // The file's rows run bottom-up.
            const std::uint8_t* src =
                bytes.data() + header.dataStart + std::size_t(header.height - 1 - y) * rowBytes;
            float* out = rgb + std::size_t(y - y0) * w * 3;
            for (std::size_t x = 0; x < w; ++x) {
                for (std::size_t c = 0; c < 3; ++c) {
                    std::uint32_t u;
                    std::memcpy(&u, src + (x * channels + (channels == 3 ? c : 0)) * 4, 4);
                    if (swap) u = __builtin_bswap32(u);
                    std::memcpy(out + x * 3 + c, &u, 4);
                }
            }
        }
    };
    return source;
}

}  // namespace probe::detail
