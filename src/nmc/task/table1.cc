#include "nmc/task/table1.h"

#include <filesystem>

#include "nmc/core/binary_io.h"
#include "nmc/core/check.h"
#include "nmc/core/file_io.h"
#include "nmc/core/gzip.h"
#include "nmc/task/metrics.h"

namespace nmc::task {
namespace {

constexpr const char* kEpisodesFile = "episodes_file";

bool IsColumn(const std::string& key) { return key.rfind("T-", 0) == 0; }

// The sidecar named by the summary's "episodes_file", checked against its
// recorded size and checksum, merged into `table` (which loses the pointer).
void MergeEpisodes(const std::string& path, Json* table) {
  const JsonReader t(*table, path);
  const JsonReader ref = t.Field(kEpisodesFile);
  const std::string name = ref.String("path");
  if (name.empty() || name.find('/') != std::string::npos)
    ref.Field("path").Fail("must name a file beside the table, not '" + name + "'");
  const std::string side =
      (std::filesystem::path(path).parent_path() / name).string();
  if (!std::filesystem::exists(side))
    ThrowInputError(side, kEpisodesFile,
                    "not found: " + path + " keeps its per-episode values there (copy both files)");
  const std::string gz = ReadFile(side);
  if (static_cast<int64_t>(gz.size()) != ref.Int("bytes") || HexChecksum(gz) != ref.String("fnv1a64"))
    ThrowInputError(side, kEpisodesFile,
                    "is not the file " + path + " recorded (size or checksum differs): the two were "
                    "written by different runs");
  const Json doc = ParseJson(GzipDecompress(gz, side), side);
  const JsonReader d(doc, side);
  if (!doc.is_object() || !d.Has("format") || d.String("format") != kTable1EpisodesFormat)
    d.Fail(std::string("expected an object with \"format\": \"") + kTable1EpisodesFormat + "\"");
  const JsonReader rows = d.Field("rows");
  if (!rows.json().is_object()) rows.Fail("expected an object of rows");
  Json& into = (*table)["rows"];
  for (auto r = rows.json().begin(); r != rows.json().end(); ++r) {
    const JsonReader row = rows.Field(r.key());
    if (!into.contains(r.key())) row.Fail("is not a row of " + path);
    if (!row.json().is_object()) row.Fail("expected an object of T-k columns");
    for (auto c = row.json().begin(); c != row.json().end(); ++c) {
      if (!into[r.key()].contains(c.key()) || !into[r.key()][c.key()].is_object())
        row.Field(c.key()).Fail("is not a column of row '" + r.key() + "' in " + path);
      into[r.key()][c.key()]["episodes"] = c.value();
    }
  }
  table->erase(kEpisodesFile);
}

}  // namespace

std::string Table1EpisodesPath(const std::string& table_path) {
  std::string stem = table_path;
  if (stem.size() > 5 && stem.compare(stem.size() - 5, 5, ".json") == 0) stem.resize(stem.size() - 5);
  return stem + ".episodes.json.gz";
}

Json LoadTable1(const std::string& path) {
  Json table = LoadJsonFile(path);
  const JsonReader t(table, path);
  if (!table.is_object()) t.Fail("expected a Table 1 object");
  if (t.Has("rows") && !t.Field("rows").json().is_object()) t.Field("rows").Fail("expected an object of rows");
  if (t.Has(kEpisodesFile)) MergeEpisodes(path, &table);
  return table;
}

Json Table1Summary(const Json& table) {
  Json t = table;
  if (!t.contains("rows")) return t;
  for (auto& row : t["rows"])
    if (row.is_object())
      for (auto c = row.begin(); c != row.end(); ++c)
        if (IsColumn(c.key()) && c.value().is_object()) c.value().erase("episodes");
  return t;
}

void SaveTable1(const std::string& path, const Json& table) {
  NMC_CHECK(table.is_object());
  Json episodes = Json::object();
  if (table.contains("rows"))
    for (auto r = table["rows"].begin(); r != table["rows"].end(); ++r)
      for (auto c = r.value().begin(); c != r.value().end(); ++c)
        if (IsColumn(c.key()) && c.value().is_object() && c.value().contains("episodes"))
          episodes[r.key()][c.key()] = c.value()["episodes"];
  Json summary = Table1Summary(table);
  summary.erase(kEpisodesFile);
  const std::string side = Table1EpisodesPath(path);
  if (episodes.empty()) {
    SaveJsonFile(path, summary);
    std::error_code ec;
    std::filesystem::remove(side, ec);  // a stale sidecar of an earlier table
    return;
  }
  const Json doc = {{"format", kTable1EpisodesFormat}, {"rows", episodes}};
  const std::string gz = GzipCompress(doc.dump() + "\n");
  WriteFileAtomic(side, gz);
  summary[kEpisodesFile] = {{"path", std::filesystem::path(side).filename().string()},
                            {"fnv1a64", HexChecksum(gz)},
                            {"bytes", static_cast<int64_t>(gz.size())}};
  SaveJsonFile(path, summary);
}

Json LoadTableToMerge(const std::string& path, const std::string& dataset,
                      const std::string& split) {
  if (!std::filesystem::exists(path)) return Json::object();
  Json table = LoadTable1(path);
  const JsonReader t(table, path);
  if (!t.Has("rows")) return table;
  const JsonReader rows = t.Field("rows");
  for (auto it = rows.json().begin(); it != rows.json().end(); ++it) {
    const JsonReader row = rows.Field(it.key());
    MetricRowFromJson(row);  // readable, or fails naming the row
    const std::string had = row.Has("dataset") ? row.String("dataset") : "";
    const std::string had_split = row.Has("split") ? row.String("split") : "";
    if (had != dataset || had_split != split)
      row.Fail("comes from " + (had.empty() ? std::string("an unrecorded dataset") : "dataset " + had) +
               ", split " + (had_split.empty() ? std::string("unrecorded") : had_split) +
               "; this run is on dataset " + dataset + ", split " + split +
               ": give another output directory");
  }
  return table;
}

}  // namespace nmc::task
