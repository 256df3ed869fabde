// Many probes in one run of probe-sh: analysed in parallel over the cores with the memory of
// the probes in flight bounded, one JSON line per probe on stdout in input order (or one file
// each in --output DIR), a bad probe reported on its line without stopping the others, a
// progress bar on a terminal and a summary line on stderr.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "inputs.h"
#include "probe/params.h"

namespace probe::cli {

struct BatchOptions {
    std::string outputDir;  // empty: JSON Lines on stdout
    bool quiet = false;     // no progress bar, no summary
    unsigned threads = 0;   // 0: the hardware's
    // Bytes of the probes analysed at once (memoryEstimate); one larger than this runs alone.
    std::uint64_t memoryBudget = std::uint64_t(512) << 20;
};

// 0 when every probe was analysed, 3 when any failed.
// `encodingGiven`: as paramsFor (analysis.h).
int runBatch(const std::vector<ProbeInput>& probes, const RequestParams& params,
             const BatchOptions& options, bool encodingGiven);

// The file --output DIR writes for `input`: its name without the extension, then the format's
// (x.hdr -> x.json, x.threejs.json, x.unity.json, x.gltf, x.glsl); "-" is "stdin".
std::string outputName(const ProbeInput& input, const std::string& format);

}  // namespace probe::cli
