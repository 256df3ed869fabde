// Streaming: a probe file projected while OpenImageIO decodes it, a band of scanlines (or one
// row of tiles) at a time, so memory stays bounded whatever the image size (the layout's
// tables, one band, the error model's small copy): an 8192 x 4096 float equirect needs
// ~40 MiB instead of the 400 MiB of its decoded pixels. Results are bit-identical to
// analyzeProbe on the same bytes (same chunks of rows, same box filter).
// Not for: six face files or raw .float; the caller
// decodes those whole. For local files (probe-sh): a Radiance, OpenEXR or PFM file is read into
// memory and analysed as an upload (analyzeProbe: our readers by row blocks, no float image;
// those they leave stream from memory), so OpenImageIO is not loaded for them; any other file
// is opened by name by OpenImageIO (loaded on first use), so the in-memory decoder's own header
// checks (decode.cpp: format sniffing) are not repeated; the header limits (pixels, decoded
// bytes) are.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "probe/probe.h"

namespace probe {

struct StreamOptions {
    ProbeOptions probe;
    int bandRows = 64;  // scanlines per read (tiled files: one row of tiles)
};

// Throws Error as analyzeProbe (decode.h, chooseLayout): Undecodable (also when OpenImageIO
// is needed and cannot be loaded), TooLarge, Unusable.
ProbeResult analyzeProbeFile(const std::string& path, const StreamOptions& options);
// The same from bytes in memory (an upload), with decode.cpp's checks in front of
// OpenImageIO (format by magic bytes, the OpenEXR header walk): the decoded float image is
// never held whole. analyzeProbe uses it for images of kStreamingTexels or more.
ProbeResult analyzeProbeBytes(std::span<const std::uint8_t> bytes, const StreamOptions& options);

constexpr std::uint64_t kStreamingTexels = std::uint64_t(1) << 24;
// The projection alone (order options.probe.order), for benchmarks: always OpenImageIO's
// streaming by name, whatever the format.
Projection projectFile(const std::string& path, const StreamOptions& options);

// Whether streaming saves memory for this file: an image (not raw .float) of at least
// `minTexels` texels, single-file options. Radiance, OpenEXR and PFM sizes come from their
// headers (the file's first MiB) without OpenImageIO; other files ask OpenImageIO. False on
// any doubt, and when OpenImageIO would be needed but cannot be loaded.
bool streamingPays(const std::string& path, const ProbeOptions& options,
                   std::uint64_t minTexels = kStreamingTexels);

}  // namespace probe
