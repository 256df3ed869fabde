// The machine a benchmark ran on, as its tables name it.
#pragma once

#include <string>

namespace probe::bench {

// The CPU model from /proc/cpuinfo ("unknown CPU" where it cannot be read).
std::string cpuModel();

}  // namespace probe::bench
