// Internal to core: the reports derived after the analysis's first pass, shared by every
// source (block_analysis.h): the sun's report in the result's frame, and model=auto's choice.
#pragma once

#include <functional>

#include "probe/model_choice.h"
#include "probe/probe.h"

namespace probe::detail {

// The extraction (paper frame) through the transforms the result's own coefficients went
// through: frame, rotation, the window's band factors, the normalisation.
SunReport sunReportOf(const SunExtraction& extraction, const ProbeResult& result);

// The result of one fixed model (order, sun) from the projection (of `order` or more).
using DeriveModel = std::function<ProbeResult(const Projection&, const ProbeOptions&)>;

// model=auto: the order 1 result, and the order 2 one with the sun, from the order 2
// projection; each candidate's error against the reference; the chosen one's result (the
// answer of that order and sun), with the choice beside it.
ProbeResult chooseModelOf(const Projection& projection, const ProbeOptions& options,
                          const DeriveModel& derive, const IrradianceReference& reference);

}  // namespace probe::detail
