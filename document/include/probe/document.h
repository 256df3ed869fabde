// The probe document of the public contract (DESIGN.md), as JSON:
// id, layout, layout_guessed, width, height, order, frame, coefficients, irradiance, matrices,
// stats, timings_ms.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "probe/probe.h"
#include "probe/probe_id.h"  // probeId: the document's id
#include "probe/sha256.h"    // sha256Hex: ids, ETags and cache checksums

namespace probe {

nlohmann::json probeDocument(const ProbeResult& result, const std::string& id);

// {"error": {"code": ..., "message": ...}}
nlohmann::json errorDocument(const std::string& code, const std::string& message);

}  // namespace probe
