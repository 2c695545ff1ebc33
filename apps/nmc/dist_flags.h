// The group flags of the commands that run over several ranks
// (docs/distributed.md): torchrun's environment variables, overridden by
// --world-size / --rank / --master-addr / --master-port.
#ifndef NMC_APPS_NMC_DIST_FLAGS_H_
#define NMC_APPS_NMC_DIST_FLAGS_H_

#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/nmc/common.h"
#include "nmc/dist/config.h"
#include "nmc/dist/group.h"

namespace nmc::app {

// A flag not given keeps the environment's value (else the default); any
// given value, -1 included, is checked.
struct DistFlags {
  int world_size = 1;
  int rank = 0;
  std::string master_addr;
  int master_port = 29500;
  CLI::Option* world_size_flag = nullptr;  // set by AddDistFlags: given or not
  CLI::Option* rank_flag = nullptr;
  CLI::Option* master_port_flag = nullptr;
};

void AddDistFlags(CLI::App* cmd, DistFlags* f);

// The flags the training commands share: --set overrides (with
// `set_help`), --fresh (with `fresh_help`), --print-config and the group
// flags. Options added after this call come after them in --help.
struct TrainFlags {
  std::vector<std::string> sets;
  bool fresh = false;
  bool print = false;
  DistFlags dist;
};
std::shared_ptr<TrainFlags> AddTrainFlags(CLI::App* cmd, const std::string& set_help,
                                          const std::string& fresh_help);

// The environment's settings with the flags given on top, checked.
dist::DistConfig ResolveDist(const DistFlags& f);

// The process's command line, recorded by main() for JoinGroup.
void SetCommandLine(int argc, char** argv);
// What the ranks of a group must agree on (dist::DistConfig::agreement),
// from the command line: the command words, each flag's values (each --set
// key on its own), and the checksum of every flag value that names a
// regular file (or a directory's dataset.json). The group flags, which
// differ by rank, are left out.
std::map<std::string, std::string> CommandAgreement(const std::vector<std::string>& args);

// Joins the group when it has more than one rank; nullptr for a single
// process (every command then runs exactly as without a group). The ranks
// first agree on CommandAgreement of the recorded command line.
std::unique_ptr<dist::Group> JoinGroup(const dist::DistConfig& c);

// In a group rank 0 owns the outputs (it alone writes them): ClaimOutputs
// on rank 0, nothing on the others.
std::vector<OutputLock> ClaimOutputsOnRankZero(const dist::DistConfig& c, const std::vector<FileFlag>& inputs,
                                               const std::vector<FileFlag>& outputs);
// KeepFinishedReport on rank 0; the other ranks give the same answer
// without saying it, so every rank keeps a finished run's report together.
bool KeepFinishedReportOnRanks(const dist::DistConfig& c, const std::string& checkpoint, bool finished);

}  // namespace nmc::app

#endif  // NMC_APPS_NMC_DIST_FLAGS_H_
