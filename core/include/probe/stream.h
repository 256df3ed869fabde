// Probe files analysed by name. Every analysis is streamed (analyzeProbe too: one driver reads
// any reader's row blocks, core/src/block_analysis.h), so memory stays bounded whatever the
// image size (the layout's tables, a block per thread, the error model's small copy; sun=1 adds
// a float per texel): an 8192 x 4096 float equirect needs ~40 MiB instead of the 400 MiB of its
// decoded pixels. What this header adds is the file: a Radiance, OpenEXR or PFM file is read
// into memory and analysed as an upload, so OpenImageIO is not loaded for it; any other file is
// opened by name by OpenImageIO (loaded on first use) and read in bands, so that its bytes are
// not held either. The in-memory decoder's own header checks (decode.cpp: format sniffing) are
// then not repeated; the header limits (pixels, decoded bytes) are. Results are bit-identical
// to analyzeProbe on the same bytes. Not for six face files or raw .float (analyzeFaces,
// analyzeProbe).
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
// The same from bytes in memory, always by OpenImageIO, with decode.cpp's checks in front of it
// (format by magic bytes, the OpenEXR header walk).
ProbeResult analyzeProbeBytes(std::span<const std::uint8_t> bytes, const StreamOptions& options);

// The size from which probe-sh opens a file by name rather than reading its bytes.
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
