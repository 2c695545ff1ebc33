#include "nmc/train/run_record.h"

#include <algorithm>

#include "nmc/core/check.h"
#include "nmc/nn/checkpoint.h"

namespace nmc::train {

Json RecordInputs(const std::string& dataset_checksum,
                  const std::vector<std::pair<std::string, std::string>>& files) {
  Json f = Json::object();
  for (const auto& [name, path] : files) f[name] = path.empty() ? Json() : nn::CheckpointRecord(path);
  return {{"dataset", dataset_checksum}, {"files", f}};
}

namespace {

bool Given(const Json& v) {
  return !v.is_null() && !(v.is_string() && v.get<std::string>().empty());
}

}  // namespace

void CheckSameRun(const std::string& last, const Json& state, const std::string& config_key,
                  const Json& config, const std::vector<std::string>& may_change,
                  const Json& inputs) {
  const Json was = state.value(config_key, Json::object());
  for (auto it = config.begin(); it != config.end(); ++it) {
    const std::string& key = it.key();
    if (std::find(may_change.begin(), may_change.end(), key) != may_change.end()) continue;
    if (was.is_object() && was.contains(key) && was[key] != it.value())
      ThrowInputError(last, "state." + config_key + "." + key,
                      "was " + was[key].dump() + " when this run started, now " +
                          it.value().dump() + " (pass --fresh to start over)");
  }
  const Json had = state.value("inputs", Json::object());
  if (!had.is_object()) return;
  if (had.contains("dataset") && had["dataset"] != inputs.value("dataset", Json()))
    ThrowInputError(last, "state.inputs.dataset",
                    "this run started on dataset " + had["dataset"].dump() + ", not " +
                        inputs.value("dataset", Json()).dump() + " (pass --fresh to start over)");
  const bool checksums = had.contains("files");
  const Json now_files = inputs.value("files", Json::object());
  for (auto it = now_files.begin(); it != now_files.end(); ++it) {
    const std::string& key = it.key();
    if (!checksums && !had.contains(key)) continue;
    const Json then = checksums ? had["files"].value(key, Json()) : had[key];
    const Json& cur = it.value();
    const std::string field = std::string("state.inputs.") + (checksums ? "files." : "") + key;
    if (Given(then) != Given(cur))
      ThrowInputError(last, field,
                      "--" + key + (Given(then) ? " was" : " was not") +
                          " given when this run started, and" + (Given(cur) ? " is" : " is not") +
                          " now (pass --fresh to start over)");
    if (checksums && Given(cur) &&
        then.value("fnv1a64", std::string()) != cur.value("fnv1a64", std::string()))
      ThrowInputError(last, field,
                      "--" + key + " " + cur.value("path", std::string()) +
                          " is not the file this run started from (checksum " +
                          then.value("fnv1a64", std::string()) + ", now " +
                          cur.value("fnv1a64", std::string()) + "; pass --fresh to start over)");
  }
}

void CheckRunKind(const std::string& last, const Json& state, const std::string& run) {
  const std::string was = state.contains("rl")                 ? "rl"
                          : state.contains("dagger_iteration") ? "dagger"
                          : state.contains("best_val_loss")    ? "bc"
                                                               : "unknown";
  if (was != run)
    ThrowInputError(last, "state",
                    "is the resume state of " + (was == "unknown" ? std::string("another kind of") : "a " + was) +
                        " run, not of this " + run + " run (give another --out, or pass --fresh to start over)");
}

void CheckFinishedRun(const std::string& state_path, const std::string& config_key,
                      const Json& config, const std::vector<std::string>& skip,
                      const Json& inputs, const std::string& run) {
  const Json state = nn::ReadCheckpointHeader(state_path).state;
  if (!run.empty()) CheckRunKind(state_path, state, run);
  CheckSameRun(state_path, state, config_key, config, skip, inputs);
}

}  // namespace nmc::train
