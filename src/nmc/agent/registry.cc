#include "nmc/agent/registry.h"

#include "nmc/core/check.h"

namespace nmc::agent {

// Each agent's file defines its factory.
std::unique_ptr<Agent> MakeNmcAgent(const LoadedAgent&, const ExecutorConfig&);
std::unique_ptr<Agent> MakePacmanAgent(const LoadedAgent&, const ExecutorConfig&);
std::unique_ptr<Agent> MakeRandomAgent(const LoadedAgent&, const ExecutorConfig&);
std::unique_ptr<Agent> MakeOracleAgent(const LoadedAgent&, const ExecutorConfig&);
std::unique_ptr<Agent> MakeForwardAgent(const LoadedAgent&, const ExecutorConfig&);

const std::vector<AgentEntry>& Agents() {
  using K = PolicyKind;
  static const std::vector<AgentEntry> agents = {
      {"nmc", "NMC: master + sub-policies (paper sec. 3)", {K::kMaster, K::kSubPolicies}, true,
       MakeNmcAgent},
      {"pacman", "EQA's PACMAN: planner + controller", {K::kPacman}, true, MakePacmanAgent},
      {"random", "uniform over the four actions, stop included", {}, true, MakeRandomAgent},
      {"oracle", "the expert's path from the spawn", {}, false, MakeOracleAgent},
      {"forward", "forward until blocked or 20 actions, then stop", {}, true, MakeForwardAgent},
  };
  return agents;
}

const AgentEntry& FindAgent(const std::string& name, const std::string& field) {
  for (const AgentEntry& a : Agents())
    if (a.name == name) return a;
  ThrowInputError(field, "model", "'" + name + "' is not one of " + AgentNames());
}

std::string AgentNames() {
  std::string s;
  for (const AgentEntry& a : Agents()) s += (s.empty() ? "" : ", ") + a.name;
  return s;
}

}  // namespace nmc::agent
