// What a training run records of its inputs and settings, and the check
// that resuming it continues the same run (docs/reliability.md, rule 1):
// every trainer (CNN, VQA, BC, RL) stores RecordInputs(...) as its state's
// "inputs" and calls CheckSameRun before it resumes.
#ifndef NMC_TRAIN_RUN_RECORD_H_
#define NMC_TRAIN_RUN_RECORD_H_

#include <string>
#include <utility>
#include <vector>

#include "nmc/core/json_util.h"

namespace nmc::train {

// {"dataset": checksum, "files": {name: {"path", "kind", "fnv1a64"} or
// null when not given}} for input files {name, path} (an empty path: not
// given).
Json RecordInputs(const std::string& dataset_checksum,
                  const std::vector<std::pair<std::string, std::string>>& files);

// Throws InputError naming `last` and the field unless resuming the run
// whose checkpoint state is `state` continues the same run:
//  * every setting of `config` other than `may_change` equals
//    state[config_key]'s (settings the record lacks pass: older runs);
//  * `inputs` (RecordInputs) has the recorded dataset and, for each input
//    file, is given exactly when it was given then, with the same checksum
//    (by content, not path: a study may move). Runs recorded before
//    checksums compare which path inputs were given.
void CheckSameRun(const std::string& last, const Json& state, const std::string& config_key,
                  const Json& config, const std::vector<std::string>& may_change,
                  const Json& inputs);

// Throws InputError naming `last` unless the resume state `state` is one
// of a `run` run ("bc", "dagger" or "rl"): the three write checkpoints of
// the same kinds (master, subpolicies, pacman), so a BC run would resume
// from a DAgger run's .last. Told by what each state holds ("rl",
// "dagger_iteration", "best_val_loss").
void CheckRunKind(const std::string& last, const Json& state, const std::string& run);

// For a command about to skip a finished run (a re-run keeps the run's
// report and writes nothing) or to resume an unfinished one, before it
// reads any data: CheckSameRun against the header of the checkpoint at
// `state_path` with `config` as the command resolved it (flags over
// defaults) and `inputs` as RecordInputs gives them for the command's
// dataset and input files: a re-run on another CNN, init or traces is
// refused as a re-run on another dataset is, and a resume under other
// settings before the minutes of feature work that would come first.
// Settings in `skip` are not compared: how long it runs, and the sections
// the trainer derives from the data (a policy's input sizes; the trainer
// compares those itself). With `run` ("bc", "dagger", "rl"), CheckRunKind
// first.
void CheckFinishedRun(const std::string& state_path, const std::string& config_key,
                      const Json& config, const std::vector<std::string>& skip,
                      const Json& inputs, const std::string& run = "");

}  // namespace nmc::train

#endif  // NMC_TRAIN_RUN_RECORD_H_
