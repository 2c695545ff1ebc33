// The group flags of the commands that run over several ranks
// (docs/distributed.md): torchrun's environment variables, overridden by
// --world-size / --rank / --master-addr / --master-port.
#ifndef NMC_APPS_NMC_DIST_FLAGS_H_
#define NMC_APPS_NMC_DIST_FLAGS_H_

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "apps/nmc/common.h"
#include "nmc/dist/config.h"
#include "nmc/dist/group.h"

namespace nmc::app {

struct DistFlags {
  int world_size = -1;  // -1: not given (the environment's, else 1)
  int rank = -1;
  std::string master_addr;
  int master_port = -1;
};

void AddDistFlags(CLI::App* cmd, DistFlags* f);

// The environment's settings with the flags given on top, checked.
dist::DistConfig ResolveDist(const DistFlags& f);

// Joins the group when it has more than one rank; nullptr for a single
// process (every command then runs exactly as without a group).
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
