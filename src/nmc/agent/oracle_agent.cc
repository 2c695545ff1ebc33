// The oracle: the expert's own actions from the spawn to the end of its
// path (or of the plan step, in a sub-policy episode). With the frozen VQA
// it gives the "ground-truth navigation" row of Table 1.
#include "nmc/agent/registry.h"

namespace nmc::agent {
namespace {

class OracleAgent : public Agent {
 public:
  void Init(Rollout& r) override {
    cursor_.assign(r.size(), 0);
    end_.assign(r.size(), 0);
    for (int i = 0; i < r.size(); ++i) {
      const EpisodeSpec& s = r.spec(i);
      cursor_[i] = s.spawn_index;
      end_[i] = s.record->path.size() - 1;
      if (s.subgoal < 0) continue;
      const std::vector<expert::PlanStep>& steps = s.record->plan.steps;
      if (s.plan_step >= 0) {
        end_[i] = steps.at(s.plan_step).end;
        continue;
      }
      for (const expert::PlanStep& st : steps)
        if (st.subgoal == s.subgoal && st.start == s.spawn_index) end_[i] = st.end;
    }
  }
  void Tick(Rollout& r, const std::vector<int>& active) override {
    for (int i : active) {
      if (cursor_[i] >= end_[i]) {
        r.End(i);
        continue;
      }
      const int a = r.spec(i).record->path.actions[cursor_[i]++];
      if (!r.Act(i, a)) r.End(i, false);
    }
  }

 private:
  std::vector<int> cursor_, end_;  // per episode: next action on the path, where it stops
};

}  // namespace

std::unique_ptr<Agent> MakeOracleAgent(const LoadedAgent&, const ExecutorConfig&) {
  return std::make_unique<OracleAgent>();
}

}  // namespace nmc::agent
