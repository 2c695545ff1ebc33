// Shared CLI plumbing: the --config / --set settings every command takes.
#ifndef NMC_APPS_NMC_COMMON_H_
#define NMC_APPS_NMC_COMMON_H_

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "nmc/core/file_io.h"
#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/house.h"

namespace nmc::app {

// Every setting of the simulator, as one JSON document
// {"agent": {...}, "generator": {...}}.
struct Settings {
  sim::AgentConfig agent;
  sim::GeneratorConfig generator;
  Json ToJson() const;
};

struct SettingsFlags {
  std::string config_path;         // --config FILE
  std::vector<std::string> sets;   // --set section.key=value
};

// Adds a seed option: a decimal integer in [0, 2^64 - 1], refused (not
// wrapped) when negative, too large or not a number, the same for every
// command's seed.
CLI::Option* AddSeedOption(CLI::App* cmd, const std::string& name, uint64_t* seed,
                           const std::string& description);

// The CLI check of a flag that sets Int field `key` of `table`: the
// table's own bounds, so that the flag and the settings refuse the same.
template <typename T>
CLI::Validator TableRange(const FieldTable<T>& table, const std::string& key) {
  const auto [lo, hi] = table.IntBounds(key);
  return CLI::Range(lo, hi);
}

// The --data flag of a command that reads a dataset (required).
CLI::Option* AddDataFlag(CLI::App* cmd, std::string* data, const std::string& help = "dataset directory");
// The --cnn flag: the frozen feature extractor's checkpoint (its default is
// the string's value).
CLI::Option* AddCnnFlag(CLI::App* cmd, std::string* cnn,
                        const std::string& help = "CNN checkpoint (frozen feature extractor)");

// Adds --config and --set to `cmd`.
void AddSettingsFlags(CLI::App* cmd, SettingsFlags* flags);
// Defaults, then the config file, then each --set in order. Throws
// InputError naming the file or the flag on a bad value.
Settings ResolveSettings(const SettingsFlags& flags);

// Applies each "a.b.c=value" of `sets` (value parsed as JSON; for a string
// field a value that is not JSON is taken as the string itself) to an
// existing field of `j`; an unknown field or a bad value throws InputError
// naming the flag and the field.
void ApplySetOverrides(Json* j, const std::vector<std::string>& sets);

// Checks an output file flag before a long job starts: the path is not a
// device or directory, and its directory can be written. Throws InputError
// naming `flag`.
void CheckOutPath(const std::string& path, const std::string& flag);

// A file flag of a command: its name and the path it was given.
struct FileFlag {
  std::string flag;  // "--cnn"
  std::string path;  // empty: not given, skipped
};

// Checks a command's outputs against its inputs before any work
// (docs/reliability.md): every output passes CheckOutPath, none is the
// same file (SameFile) as an input, counting the files a checkpoint comes
// with (<out>.json, .last, .history.json, .eval.json), and each is locked
// (OutputLock) so that a second run on it is refused. The locks hold until
// the returned vector is destroyed. Throws InputError naming both flags.
std::vector<OutputLock> ClaimOutputs(const std::vector<FileFlag>& inputs,
                                     const std::vector<FileFlag>& outputs);
// As ClaimOutputs, for an output directory: an existing one is checked
// with CheckWritableDir, a new one is not created (the command creates it
// when it writes) but the folder it would go in must be writable; locked as
// "<dir>.lock" beside it.
std::vector<OutputLock> ClaimOutputDir(const std::vector<FileFlag>& inputs, const FileFlag& dir);

// Training commands resume, so re-running a finished one trains nothing.
// True (after saying so) when `finished` and `<checkpoint>.json` exists:
// the caller then keeps that report of the run that did the work instead
// of overwriting it with a no-op's timing.
bool KeepFinishedReport(const std::string& checkpoint, bool finished);
// Unless `fresh`: throws InputError naming `state` (the run's resume state,
// "<checkpoint>.last") when it is gone while `checkpoint` and its report
// (<checkpoint>.json) are there, since whether that run finished can then
// not be told and a re-run would silently train it again.
void RefuseLostResumeState(const std::string& checkpoint, const std::string& state, bool fresh);

// The shipped models directory: `given` when not empty, else the first of
// ./models, <binary>/../share/nmc/models (an installed nmc) and the
// source tree's models/ (a build tree's nmc) that holds a manifest.json,
// so that nmc runs from any folder. Throws InputError naming `flag` and
// every place it looked when none does.
std::string ResolveModelsDir(const std::string& given, const std::string& flag);

// --print-config on a training command: it prints the settings it resolved
// from its flags and every default (the "config" its report records) and
// exits before reading any input. scripts/check_results.py compares a
// committed study's recorded settings with what today's code resolves.
void AddPrintConfigFlag(CLI::App* cmd, bool* print);
// Prints `config` (indented JSON) when `print`; returns `print`.
bool PrintConfig(bool print, const Json& config);

// Loads a house file, or generates the house of `seed` when path is empty.
sim::House HouseFromFlags(const std::string& path, uint64_t seed,
                          const Settings& settings);

// Writes `settings` as config.json in `dir` so a run can be repeated.
void WriteRunConfig(const std::string& dir, const Settings& settings,
                    const Json& extra);

}  // namespace nmc::app

#endif  // NMC_APPS_NMC_COMMON_H_
