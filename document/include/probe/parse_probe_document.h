// The inverse of probeDocument (document.h): a probe document read back into the typed
// ProbeResult it was written from, so that a layer holding the cached JSON (the server's
// previews) works on typed data. probeDocument(parseProbeDocument(d).result, id) == d for
// every document probeDocument writes (tests/document).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "probe/probe.h"

namespace probe {

struct ParsedProbeDocument {
    ProbeResult result;
    std::string id;
};

// Throws Error(Internal, "internal") when `document` is not a probe document (a missing or
// mistyped field, an unknown layout, frame, window or statistic name).
ParsedProbeDocument parseProbeDocument(const nlohmann::json& document);

}  // namespace probe
