// What this process holds, read from /proc (Linux): resident memory, open
// file descriptors, threads. For the resource checks (`nmc bench memory`,
// the memory-flatness test). And the machine's CPU model, for reports.
#ifndef NMC_CORE_RESOURCES_H_
#define NMC_CORE_RESOURCES_H_

#include <cstdint>
#include <string>

namespace nmc {

struct Resources {
  int64_t resident_bytes = 0;  // VmRSS
  int open_fds = 0;            // entries of /proc/self/fd
  int threads = 0;             // Threads: of /proc/self/status
};

// The current figures; zeros where /proc cannot be read.
Resources CurrentResources();

// The "model name" of /proc/cpuinfo; "unknown" where it cannot be read.
std::string CpuModel();

}  // namespace nmc

#endif  // NMC_CORE_RESOURCES_H_
