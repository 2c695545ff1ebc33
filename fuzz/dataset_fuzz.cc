// Fuzzes one file of a dataset directory (NMC_FUZZ_FILE: dataset.json,
// questions.json, plans.json or vocab.json) through eqa::LoadDataset. The
// other files come from a real tiny dataset (NMC_FUZZ_DATASET, built by
// scripts/fuzz.sh); the fuzzed file's checksum is recorded in dataset.json
// so that the reader's own checks are reached, not only the checksum.
#include <filesystem>

#include "fuzz/fuzz_common.h"
#include "nmc/core/binary_io.h"
#include "nmc/core/json_util.h"
#include "nmc/eqa/dataset.h"

#ifndef NMC_FUZZ_FILE
#error "compile with -DNMC_FUZZ_FILE=\"questions.json\" (or another dataset file)"
#endif

namespace {

std::string g_dir;   // a private copy of the dataset
nmc::Json g_meta;    // its dataset.json

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string base = nmc::fuzz::EnvDir("NMC_FUZZ_DATASET");
  if (base.empty() || !std::filesystem::exists(base + "/dataset.json")) {
    std::fprintf(stderr, "set NMC_FUZZ_DATASET to a dataset directory (scripts/fuzz.sh does)\n");
    std::exit(2);
  }
  const std::string seeds = nmc::fuzz::SeedDir();
  if (!seeds.empty()) {
    nmc::fuzz::WriteSeed(seeds, NMC_FUZZ_FILE, nmc::ReadFile(base + "/" NMC_FUZZ_FILE));
    std::exit(0);
  }
  g_dir = nmc::fuzz::Scratch() + "/dataset";
  std::filesystem::copy(base, g_dir, std::filesystem::copy_options::recursive |
                                         std::filesystem::copy_options::overwrite_existing);
  g_meta = nmc::LoadJsonFile(g_dir + "/dataset.json");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::string file = NMC_FUZZ_FILE;
  nmc::WriteFileAtomic(g_dir + "/" + file, bytes);
  if (file != "dataset.json") {
    nmc::Json meta = g_meta;
    meta["checksums"][file] = nmc::HexChecksum(bytes);
    nmc::SaveJsonFile(g_dir + "/dataset.json", meta);
  }
  nmc::fuzz::ExpectOnlyInputErrors([&] { nmc::eqa::LoadDataset(g_dir); });
  return 0;
}
