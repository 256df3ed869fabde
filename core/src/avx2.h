// Private to core: whether code compiled for AVX2 (`__attribute__((target("avx2")))`, never with
// FMA, so that each product and sum rounds as in the baseline build) runs on this CPU.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PROBE_HAVE_AVX2_KERNEL 1
#endif

namespace probe::detail {

// Whether the CPU has AVX2 and PROBE_NO_AVX2 is not set in the environment (PROBE_NO_AVX2=1
// turns the AVX2 code off, for comparisons).
bool useAvx2();

}  // namespace probe::detail
