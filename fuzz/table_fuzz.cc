// Fuzzes Table 1's reader as `nmc eval eqa` and `nmc eval compare` use it:
// task::LoadTableToMerge on the file (every row's columns and its dataset
// and split checked), then the paired comparison of its first two rows.
#include "fuzz/fuzz_common.h"
#include "nmc/core/json_util.h"
#include "nmc/task/metrics.h"

namespace {

nmc::Json Row(const std::string& dataset) {
  nmc::task::EpisodeColumn c;
  for (int q = 0; q < 3; ++q) {
    c.question.push_back(q);
    nmc::task::EpisodeMetrics m;
    m.d0 = 3 + q;
    m.dT = 1.5 * q;
    m.d_delta = m.d0 - m.dT;
    m.correct = q % 2;
    c.metrics.push_back(m);
  }
  nmc::Json col = nmc::task::Average(c.metrics).ToJson();
  col["episodes"] = nmc::task::EpisodeColumnToJson(c);
  return {{"T-10", col}, {"T-30", col}, {"dataset", dataset}, {"split", "test"}};
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = nmc::fuzz::SeedDir();
  if (seeds.empty()) return 0;
  const nmc::Json t = {{"split", "test"}, {"rows", {{"NMC", Row("abc")}, {"PACMAN", Row("abc")}}}};
  nmc::fuzz::WriteSeed(seeds, "table1.json", t.dump(1));
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = nmc::fuzz::Scratch() + "/table1.json";
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    nmc::WriteFileAtomic(path, std::string(reinterpret_cast<const char*>(data), size));
    const nmc::Json t = nmc::task::LoadTableToMerge(path, "abc", "test");
    if (!t.contains("rows") || t["rows"].size() < 2) return;
    const nmc::JsonReader rows = nmc::JsonReader(t, path).Field("rows");
    auto it = t["rows"].begin();
    const std::string a = it.key(), b = (++it).key();
    nmc::task::PairedComparison(rows.Field(a), rows.Field(b));
  });
  return 0;
}
