// projection-bench --only tolerance: the removed `tolerance=EPS` mode (tolerance_levels.h)
// against the default, in time and coefficient error, on the real probes.
#pragma once

#include <string>

namespace probe::bench {

// Every probe of `sharedProbes` (../shared/probes; skipped, saying so, when absent) and of
// `webProbes` (web/probes), and rooitou_park resized to 2k, 4k and 8k by oiiotool into `tmp`.
void toleranceRows(const std::string& sharedProbes, const std::string& webProbes,
                   const std::string& tmp, bool quick);

}  // namespace probe::bench
