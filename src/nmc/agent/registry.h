// The agents the executor can run, by name: one line each in registry.cc
// (docs/architecture.md, "How to add an agent").
#ifndef NMC_AGENT_REGISTRY_H_
#define NMC_AGENT_REGISTRY_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nmc/agent/agent.h"
#include "nmc/agent/models.h"

namespace nmc::agent {

using AgentFactory =
    std::function<std::unique_ptr<Agent>(const LoadedAgent& agent, const ExecutorConfig& config)>;

struct AgentEntry {
  std::string name;                // "nmc": --model, traces, Table 1 rows
  std::string help;                // one line for --help and the docs
  std::vector<PolicyKind> needs;   // the checkpoints LoadAgent loads for it
  bool free_spawns = true;         // runs from a pose off the expert path
  AgentFactory make;               // a new agent for one batch of episodes
};

// Every registered agent, in registration order.
const std::vector<AgentEntry>& Agents();
// The agent called `name`; else throws InputError naming `field` and the
// registered names.
const AgentEntry& FindAgent(const std::string& name, const std::string& field);
// "nmc, pacman, random, oracle".
std::string AgentNames();

}  // namespace nmc::agent

#endif  // NMC_AGENT_REGISTRY_H_
