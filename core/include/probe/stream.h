// Streaming: a probe file projected while OpenImageIO decodes it, a band of scanlines (or one
// row of tiles) at a time, so memory stays bounded whatever the image size (the layout's
// tables, one band, the error model's small copy): an 8192 x 4096 float equirect needs
// ~40 MiB instead of the 400 MiB of its decoded pixels. Results are bit-identical to
// analyzeProbe on the same bytes (same chunks of rows, same box filter).
// Not for: six face files, raw .float, tolerance=EPS (needs the whole image); the caller
// decodes those whole. For local files (probe-sh): OpenImageIO opens the file by name, so the
// in-memory decoder's own header checks (decode.cpp: format sniffing, the OpenEXR header walk)
// are not repeated; the header limits (pixels, decoded bytes) are.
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

// Throws Error as analyzeProbe (decode.h, chooseLayout): Undecodable, TooLarge, Unusable.
ProbeResult analyzeProbeFile(const std::string& path, const StreamOptions& options);
// The same from bytes in memory (an upload), with decode.cpp's checks in front of
// OpenImageIO (format by magic bytes, the OpenEXR header walk): the decoded float image is
// never held whole. analyzeProbe uses it for images of kStreamingTexels or more.
ProbeResult analyzeProbeBytes(std::span<const std::uint8_t> bytes, const StreamOptions& options);

constexpr std::uint64_t kStreamingTexels = std::uint64_t(1) << 24;
// The projection alone (order options.probe.order), for benchmarks.
Projection projectFile(const std::string& path, const StreamOptions& options);

// Whether streaming saves memory for this file: an image (not raw .float) of at least
// `minTexels` texels, readable by OpenImageIO, single-file options. False on any doubt.
bool streamingPays(const std::string& path, const ProbeOptions& options,
                   std::uint64_t minTexels = kStreamingTexels);

}  // namespace probe
