// What an EQA episode did, call by call, as Table 1 keeps it per episode
// (docs/evaluation.md, "Subgoal calls"): each subgoal the master called,
// with its sub-policy's task, argument, actions and how the call ended,
// and how the episode ended. Compact enough to commit with the results, so
// that later analyses (scripts/call_breakdown.py) need no cache.
#ifndef NMC_AGENT_CALLS_H_
#define NMC_AGENT_CALLS_H_

#include <map>
#include <vector>

#include "nmc/agent/agent.h"
#include "nmc/agent/episodes.h"
#include "nmc/core/json_util.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/trace.h"

namespace nmc::agent {

enum class CallEnd : int {
  kSuccess = 0,   // stopped where stopping succeeds (task::SubgoalTarget::Success)
  kStopElsewhere, // stopped anywhere else
  kCap,           // ran into the sub-policy's or the episode's action cap
};
const EnumNames<CallEnd>& CallEndNames();  // "success", "elsewhere", "cap"

struct SubgoalCall {
  int subgoal = 0;
  expert::Task task = expert::Task::kFindObject;
  int argument = 0;  // SubPolicyOf(subgoal).argument
  int actions = 0;
  CallEnd end = CallEnd::kStopElsewhere;
};

// The calls of one trace. A call's goal is judged from the room it was
// called in, as an ideal sub-policy's would be (any instance of the
// object type; exit-room: any other room); `cfg` gives the caps.
std::vector<SubgoalCall> SubgoalCalls(const EpisodeSpec& spec, const task::Trace& trace,
                                      const ExecutorConfig& cfg, task::TargetCache* targets);

// How an episode ended: "answer" (the agent's own answer / stop), "cap"
// (the episode's action cap), "master" (the master's decision cap).
const char* EpisodeEnd(const task::Trace& trace, const ExecutorConfig& cfg);

// Per T-k, in the order of ScoreEqaEpisodes' columns: {"calls": [[[task,
// argument, actions, end], ...] per episode], "end": [...], "answer":
// [...]} (task and end by name).
std::map<int, Json> EpisodeCallColumns(const std::vector<EpisodeSpec>& specs,
                                       const std::vector<task::Trace>& traces,
                                       const ExecutorConfig& cfg);

}  // namespace nmc::agent

#endif  // NMC_AGENT_CALLS_H_
