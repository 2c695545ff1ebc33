// Wall time for reports and benchmarks: one clock, one way to read it.
#ifndef NMC_CORE_STOPWATCH_H_
#define NMC_CORE_STOPWATCH_H_

#include <chrono>

namespace nmc {

using Clock = std::chrono::steady_clock;

// Seconds from `t0` to now.
inline double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace nmc

#endif  // NMC_CORE_STOPWATCH_H_
