#include "nmc/agent/calls.h"

#include "nmc/agent/decompose.h"
#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"

namespace nmc::agent {

const EnumNames<CallEnd>& CallEndNames() {
  static const EnumNames<CallEnd> names = {{CallEnd::kSuccess, "success"},
                                           {CallEnd::kStopElsewhere, "elsewhere"},
                                           {CallEnd::kCap, "cap"}};
  return names;
}

std::vector<SubgoalCall> SubgoalCalls(const EpisodeSpec& spec, const task::Trace& trace,
                                      const ExecutorConfig& cfg, task::TargetCache* targets) {
  std::vector<SubgoalCall> out;
  const int n = static_cast<int>(trace.subgoals.size());
  for (int k = 0; k < n; ++k) {
    const task::SubgoalSpan& sp = trace.subgoals[k];
    SubgoalCall c;
    c.subgoal = sp.subgoal;
    const SubgoalRun run = SubPolicyOf(sp.subgoal);
    c.task = run.task;
    c.argument = run.argument;
    c.actions = sp.end - sp.start;
    // The last call of an episode that ended at its action cap did not stop.
    const bool episode_cap = k == n - 1 && !trace.stopped &&
                             static_cast<int>(trace.actions.size()) >= cfg.max_actions;
    if (c.actions >= cfg.subgoal_max_actions || episode_cap) {
      c.end = CallEnd::kCap;
    } else {
      const sim::Pose& from = trace.poses.at(sp.start);
      const sim::Pose& at = trace.poses.at(sp.end);
      task::SubgoalGoal g;
      g.subgoal = sp.subgoal;
      g.start_room = spec.world->house().RoomAt(from.x, from.z);
      c.end = CallEnd::kStopElsewhere;
      if (g.start_room >= 0) {
        try {
          if (targets->Get(spec.world->nav(), g)->Success(at)) c.end = CallEnd::kSuccess;
        } catch (const InputError&) {
          // No target from that room (e.g. find-room of the room it is in).
        }
      }
    }
    out.push_back(c);
  }
  return out;
}

const char* EpisodeEnd(const task::Trace& trace, const ExecutorConfig& cfg) {
  if (trace.stopped) return "answer";
  if (static_cast<int>(trace.actions.size()) >= cfg.max_actions) return "cap";
  return "master";
}

std::map<int, Json> EpisodeCallColumns(const std::vector<EpisodeSpec>& specs,
                                       const std::vector<task::Trace>& traces,
                                       const ExecutorConfig& cfg) {
  NMC_CHECK(specs.size() == traces.size());
  task::TargetCache targets;
  std::map<int, Json> by_k;
  for (size_t i = 0; i < specs.size(); ++i) {
    Json& col = by_k[specs[i].k];
    if (col.is_null()) col = {{"calls", Json::array()}, {"end", Json::array()}, {"answer", Json::array()}};
    Json calls = Json::array();
    for (const SubgoalCall& c : SubgoalCalls(specs[i], traces[i], cfg, &targets))
      calls.push_back({expert::TaskName(c.task), c.argument, c.actions, CallEndNames().Name(c.end)});
    col["calls"].push_back(std::move(calls));
    col["end"].push_back(EpisodeEnd(traces[i], cfg));
    col["answer"].push_back(traces[i].answer);
  }
  return by_k;
}

}  // namespace nmc::agent
