// Internal to core: OpenEXR scanline files read from memory with OpenEXR's own library (the one
// OpenImageIO reads them with), by blocks of rows straight into RGB floats: no half buffer,
// no separate half-to-float pass, no copy of the whole image. OpenEXR converts half to float
// exactly as it stores, so the floats are those of OpenImageIO's read_image bit for bit.
//
// Taken: one part, scanlines, increasing y, a data window at (0, 0), channels exactly R, G, B
// or R, G, B, A, all of one type (half or float) and unsubsampled, any compression of
// OpenEXR 3.1 (none, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A, DWAA, DWAB). Anything else (tiles,
// mipmaps, deep data, several parts, layers, luminance-chroma, other channels, mixed or
// integer types, an offset data window, another line order) is left to OpenImageIO, and so is
// any file on which OpenEXR fails here: OpenImageIO then decodes it or refuses it as it does
// any file, with its own words.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <utility>

namespace probe::detail {

struct OpenExrScan {
    int width = 0, height = 0;
    int channels = 3;   // R G B, or R G B A
    int chunkRows = 1;  // scanlines per chunk of the compression (blocks are whole chunks)
};

// Whether this reader takes the file, from the file's own header (the form above, where
// OpenImageIO's read_image gives R, G, B as stored in one float type); nullopt: leave it to
// OpenImageIO. Never loads OpenImageIO.
std::optional<OpenExrScan> scanOpenExr(std::span<const std::uint8_t> bytes);

// The data window's width and height of part 0, from the header alone (the first bytes of a
// file suffice); nullopt when it cannot be read.
std::optional<std::pair<int, int>> openExrSize(std::span<const std::uint8_t> bytes);

// OpenEXR failed on the file (corrupt or truncated data): the caller goes to OpenImageIO.
struct OpenExrFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// One thread's reader of a scanned file (each thread opens its own: an OpenEXR input file is
// not shared between threads). The bytes must outlive it.
class OpenExrRows {
  public:
    explicit OpenExrRows(std::span<const std::uint8_t> bytes);  // throws OpenExrFailure
    ~OpenExrRows();
    OpenExrRows(const OpenExrRows&) = delete;
    OpenExrRows& operator=(const OpenExrRows&) = delete;

    // Scanlines y0 .. y0 + count - 1 as RGB floats (3 per texel, row-major) into `rgb`.
    // Throws OpenExrFailure.
    void read(int y0, int count, float* rgb);

  private:
    struct State;
    std::unique_ptr<State> state_;
};

}  // namespace probe::detail
