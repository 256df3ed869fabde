// Internal to core: the streaming analysis (stream.cpp) of an image already opened, so that
// analyzeProbe opens an upload once whether it streams it or decodes it whole.
#pragma once

#include "image_input.h"
#include "probe/stream.h"

namespace probe::detail {

// An opened file projected while it decodes (analyzeProbeBytes' work after openImage).
ProbeResult analyzeOpened(OpenedImage& opened, const StreamOptions& options);

}  // namespace probe::detail
