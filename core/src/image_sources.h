// Internal to core: every reader as a row-block source (block_analysis.h), so that one driver
// analyses or decodes any probe: our readers (Radiance, OpenEXR, PFM), OpenImageIO's
// (scanlines in bands, or rows of tiles), Debevec's raw .float, an image already in memory,
// and six faces side by side as a strip.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "block_analysis.h"
#include "oiio_plugin.h"
#include "openexr.h"
#include "probe/decode.h"

namespace probe::detail {

// The reader `options` choose for the bytes: raw .float when options.raw; else, by the magic
// bytes, ours for the Radiance, OpenEXR and PFM files they take, OpenImageIO's for the others
// (loaded on first use). Limits are checked from the header, before any pixel. `bytes`
// outlive the source. Throws Error: Undecodable (also when OpenImageIO is needed and cannot
// be loaded), TooLarge, Unusable. An OpenEXR source's rows may throw OpenExrFailure (then
// withOpenExrFallback reads the file again).
RowBlockSource openSource(std::span<const std::uint8_t> bytes, const DecodeOptions& options);

// use(options); when OpenEXR fails on a file mid-way (OpenExrFailure), use again with the
// OpenEXR files left to OpenImageIO (options.openexr), which decodes them or refuses them in
// its own words.
template <class Use>
auto withOpenExrFallback(const DecodeOptions& options, Use use) {
    try {
        return use(options);
    } catch (const OpenExrFailure&) {
        DecodeOptions oiio = options;
        oiio.openexr = OpenExrReader::OpenImageIO;
        return use(oiio);
    }
}

// An image opened with OpenImageIO, read in bands of `bandRows` scanlines (a tiled file: a row
// of tiles), in row order whatever the threads (a mutex and a turn per band); `reopen` opens it
// again for rows asked for a second time. Throws TooLarge, Unusable ("no_channels"); its rows
// throw Unusable ("corrupt_image").
RowBlockSource oiioSource(std::unique_ptr<OiioImage> input,
                          std::function<std::unique_ptr<OiioImage>()> reopen,
                          const DecodeLimits& limits, int bandRows = 64);

// An image already decoded (analyzeImage): its texels as they are, no pixel rules. `image`
// outlives the source.
RowBlockSource imageSource(const Image& image);

// Six square faces of one size, px nx py ny pz nz, as the 6:1 strip of assembleFaces; each
// face's pixel rules its own. Throws Error(Unusable, "wrong_shape") otherwise.
RowBlockSource facesSource(std::array<RowBlockSource, 6> faces);

}  // namespace probe::detail
