// Fuzzes the paths.bin decoder (eqa::DecodePaths) against the records of a
// real tiny dataset (NMC_FUZZ_DATASET).
#include "fuzz/fuzz_common.h"
#include "nmc/eqa/dataset.h"

namespace {
std::vector<nmc::eqa::QuestionRecord> g_records;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string base = nmc::fuzz::EnvDir("NMC_FUZZ_DATASET");
  if (base.empty()) {
    std::fprintf(stderr, "set NMC_FUZZ_DATASET to a dataset directory (scripts/fuzz.sh does)\n");
    std::exit(2);
  }
  const nmc::eqa::Dataset d = nmc::eqa::LoadDataset(base);
  const std::string seeds = nmc::fuzz::SeedDir();
  if (!seeds.empty()) {
    nmc::fuzz::WriteSeed(seeds, "paths.bin", nmc::eqa::EncodePaths(d.questions));
    std::exit(0);
  }
  g_records = d.questions;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  std::vector<nmc::eqa::QuestionRecord> records = g_records;
  nmc::fuzz::ExpectOnlyInputErrors([&] { nmc::eqa::DecodePaths(bytes, "fuzz", &records); });
  return 0;
}
