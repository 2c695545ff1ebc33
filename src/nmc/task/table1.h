// Table 1 on disk: `nmc eval eqa` writes it; eval compare, the study
// report, `models ship` and the scripts (scripts/table1_io.py) read it.
//
//   DIR/table1.json  {"split", "executor", "rows": {"<label>": {"agent",
//                    "checkpoints", "data", "dataset", "split", "seconds",
//                    "executor", "T-<k>": {MetricMeans, "count", "ci95"}}},
//                    "episodes_file": {"path", "fnv1a64", "bytes"}}
//   DIR/table1.episodes.json.gz  {"format": "nmc-table1-episodes",
//                    "rows": {"<label>": {"T-<k>": {per-episode columns}}}}
//
// The summary stays plain JSON (read in a diff, in the manifest); the
// per-episode columns (task::EpisodeColumnToJson with "calls") go to a gzip
// sidecar, a tenth of their plain size. In memory a table is one document
// with each column's "episodes" in place, as if the two were one file.
#ifndef NMC_TASK_TABLE1_H_
#define NMC_TASK_TABLE1_H_

#include <string>

#include "nmc/core/json_util.h"

namespace nmc::task {

inline constexpr const char* kTable1EpisodesFormat = "nmc-table1-episodes";

// The sidecar's path beside a table: DIR/table1.json -> DIR/table1.episodes.json.gz
// (any name X.json -> X.episodes.json.gz).
std::string Table1EpisodesPath(const std::string& table_path);

// Reads the table at `path` with its episodes merged in. A table that
// keeps its episodes inline (written before the sidecar) reads as it is.
// Throws InputError naming the file and field if the table is not an
// object with a "rows" object, the sidecar is missing, damaged or not the
// one the table recorded (size and checksum), or names a row or T-k the
// table lacks.
Json LoadTable1(const std::string& path);

// The table without any column's "episodes": what the manifest ships.
Json Table1Summary(const Json& table);

// Writes `table` (as LoadTable1 returns it) to `path` and its sidecar, each
// atomically, the sidecar first: a reader never sees a summary whose
// sidecar is not there. A table without episodes writes no sidecar and
// removes a stale one.
void SaveTable1(const std::string& path, const Json& table);

// Table 1 files merge rows across runs; each row records the dataset
// (eqa::Dataset::checksum, key "dataset") and the split its episodes came
// from, and rows of other datasets or splits never meet in one table or
// one comparison.
//
// The table at `path` to add rows of a run on `dataset` / `split` to (an
// empty table when the file does not exist), read and checked before the
// run: "rows" an object of rows, each with readable T-k columns and this
// dataset and split. Throws InputError naming the path and the row.
Json LoadTableToMerge(const std::string& path, const std::string& dataset,
                      const std::string& split);

}  // namespace nmc::task

#endif  // NMC_TASK_TABLE1_H_
