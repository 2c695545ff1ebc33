// Shared pieces of the libFuzzer targets (scripts/fuzz.sh builds and runs
// them under ASan + UBSan, preset fuzz). A target feeds the fuzzer's bytes
// to one reader; nmc::InputError is the expected answer to bad input, and
// anything else (a crash, a sanitizer report, an InternalError, another
// exception) is a finding.
#ifndef NMC_FUZZ_FUZZ_COMMON_H_
#define NMC_FUZZ_FUZZ_COMMON_H_

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "nmc/core/check.h"
#include "nmc/core/file_io.h"

namespace nmc::fuzz {

// Runs `fn`, accepting an InputError (bad input, reported properly).
template <typename Fn>
void ExpectOnlyInputErrors(Fn fn) {
  try {
    fn();
  } catch (const InputError&) {
  }
}

// The directory named by environment variable `name`, or "".
inline std::string EnvDir(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// NMC_FUZZ_WRITE_SEEDS=DIR: the target writes seed inputs made by the
// project's own writers into DIR and exits (scripts/fuzz.sh builds the seed
// corpora this way, so no binary corpus lives in the repository).
inline std::string SeedDir() { return EnvDir("NMC_FUZZ_WRITE_SEEDS"); }

inline void WriteSeed(const std::string& dir, const std::string& name, const std::string& bytes) {
  MakeDirs(dir);
  WriteFileAtomic(dir + "/" + name, bytes);
}

// A scratch directory of this process (removed at exit by scripts/fuzz.sh).
inline std::string Scratch() {
  const std::string base = EnvDir("NMC_FUZZ_SCRATCH").empty() ? "/tmp" : EnvDir("NMC_FUZZ_SCRATCH");
  const std::string dir = base + "/nmc_fuzz_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace nmc::fuzz

#endif  // NMC_FUZZ_FUZZ_COMMON_H_
