// Scratch files for the tests: one folder per test process under
// GoogleTest's temp dir (ctest runs every case in a process of its own, so
// no two cases share a folder).
#ifndef NMC_CORE_TEST_FILES_H_
#define NMC_CORE_TEST_FILES_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "nmc/core/check.h"

namespace nmc::testing {

// <temp dir>/<prefix>_<pid>: this process's scratch root for one test file.
inline std::filesystem::path ScratchRoot(const std::string& prefix) {
  return std::filesystem::path(::testing::TempDir()) / (prefix + "_" + std::to_string(getpid()));
}

// A fresh, empty directory <ScratchRoot(prefix)>/<name>.
inline std::string FreshDir(const std::string& prefix, const std::string& name) {
  const std::filesystem::path dir = ScratchRoot(prefix) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// Writes `bytes` to `path` (replacing it); fails the test if that fails.
inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  ASSERT_TRUE(out.good()) << path;
}

// The message of the InputError that `fn` throws ("" if none).
inline std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace nmc::testing

#endif  // NMC_CORE_TEST_FILES_H_
