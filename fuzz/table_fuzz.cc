// Fuzzes Table 1's reader as `nmc eval eqa` and `nmc eval compare` use it:
// task::LoadTableToMerge on the file (every row's columns and its dataset
// and split checked, the episodes sidecar merged in), then the paired
// comparison of its first two rows. The input's first byte picks what is
// fuzzed:
//   'S' the rest is the sidecar's gzip bytes, beside a summary that records
//       their size and checksum (the gzip reader);
//   'J' the rest is the sidecar's JSON, compressed here (the merge);
//   anything else: the whole input is table1.json, with no sidecar.
#include "fuzz/fuzz_common.h"
#include "nmc/core/binary_io.h"
#include "nmc/core/gzip.h"
#include "nmc/core/json_util.h"
#include "nmc/task/metrics.h"
#include "nmc/task/table1.h"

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

nmc::Json Table() { return {{"split", "test"}, {"rows", {{"NMC", Row("abc")}, {"PACMAN", Row("abc")}}}}; }

// The summary of Table() pointing at a sidecar of `gz`.
std::string SummaryFor(const std::string& gz) {
  nmc::Json s = nmc::task::Table1Summary(Table());
  s["episodes_file"] = {{"path", "table1.episodes.json.gz"},
                        {"fnv1a64", nmc::HexChecksum(gz)},
                        {"bytes", static_cast<int64_t>(gz.size())}};
  return s.dump(1);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const std::string seeds = nmc::fuzz::SeedDir();
  if (seeds.empty()) return 0;
  const nmc::Json t = Table();
  nmc::fuzz::WriteSeed(seeds, "table1.json", t.dump(1));
  nmc::Json episodes = {{"format", nmc::task::kTable1EpisodesFormat}};
  for (const char* r : {"NMC", "PACMAN"})
    for (const char* k : {"T-10", "T-30"}) episodes["rows"][r][k] = t["rows"][r][k]["episodes"];
  nmc::fuzz::WriteSeed(seeds, "sidecar_json", "J" + episodes.dump());
  nmc::fuzz::WriteSeed(seeds, "sidecar_gz", "S" + nmc::GzipCompress(episodes.dump()));
  std::exit(0);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = nmc::fuzz::Scratch();
  static const std::string path = dir + "/table1.json";
  const std::string in(reinterpret_cast<const char*>(data), size);
  nmc::fuzz::ExpectOnlyInputErrors([&] {
    const char mode = in.empty() ? ' ' : in[0];
    if (mode == 'S' || mode == 'J') {
      const std::string gz = mode == 'S' ? in.substr(1) : nmc::GzipCompress(in.substr(1));
      nmc::WriteFileAtomic(nmc::task::Table1EpisodesPath(path), gz);
      nmc::WriteFileAtomic(path, SummaryFor(gz));
    } else {
      nmc::WriteFileAtomic(path, in);
    }
    const nmc::Json t = nmc::task::LoadTableToMerge(path, "abc", "test");
    if (!t.contains("rows") || t["rows"].size() < 2) return;
    const nmc::JsonReader rows = nmc::JsonReader(t, path).Field("rows");
    auto it = t["rows"].begin();
    const std::string a = it.key(), b = (++it).key();
    nmc::task::PairedComparison(rows.Field(a), rows.Field(b));
  });
  return 0;
}
