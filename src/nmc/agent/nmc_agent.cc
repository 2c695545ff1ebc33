// NMC (paper sec. 3): the master picks a subgoal, its sub-policy acts until
// it stops or reaches its cap, then the master decides again; answer ends
// the episode. In sub-policy episodes only the spec's sub-policy runs.
#include <algorithm>

#include "nmc/agent/decompose.h"
#include "nmc/agent/registry.h"
#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"
#include "nmc/task/subgoal_task.h"

namespace nmc::agent {
namespace {

class NmcAgent : public Agent {
 public:
  NmcAgent(const LoadedAgent& agent, const ExecutorConfig& cfg) : p_(agent.policies), cfg_(cfg) {}

  void Init(Rollout& r) override {
    const int n = r.size();
    NMC_CHECK_MSG(p_.subpolicies || cfg_.ideal_subpolicies, "NMC needs sub-policies");
    eps_.assign(n, State());
    hs_ = torch::zeros({n, p_.subpolicies ? p_.subpolicies->config().hidden : 1});
    bool need_master = false;
    for (int i = 0; i < n; ++i) need_master |= !r.subgoal_episode(i);
    if (need_master) {
      NMC_CHECK_MSG(p_.master, "NMC needs a master policy");
      hm_ = torch::zeros({n, p_.master->config().hidden});
      torch::Tensor tok, len;
      EncodeQuestions(p_.vocab, r.QuestionTexts(), &tok, &len);
      q_ = p_.master->EncodeQuestion(tok, len);
    }
    for (int i = 0; i < n; ++i) {
      if (r.subgoal_episode(i)) continue;
      if (cfg_.warm_start == WarmStart::kNone || r.spec(i).spawn_index == 0) continue;
      Warm(r, i);
    }
  }

  void Tick(Rollout& r, const std::vector<int>& active) override {
    std::vector<int> m;
    for (int i : active)
      if (r.subgoal(i) < 0) m.push_back(i);
    if (!m.empty()) MasterStep(r, m);
    if (cfg_.ideal_subpolicies) {
      for (const int i : r.Active([&](int i) { return r.subgoal(i) >= 0; }))
        SubpolicyAct(r, i, eps_[i].ideal ? task::IdealAction(*eps_[i].ideal, r.pose(i)) : sim::kStop);
      return;
    }
    for (const expert::Task task :
         {expert::Task::kExitRoom, expert::Task::kFindRoom, expert::Task::kFindObject}) {
      const std::vector<int> s = r.Active(
          [&](int i) { return r.subgoal(i) >= 0 && SubPolicyOf(r.subgoal(i)).task == task; });
      if (!s.empty()) SubpolicyStep(r, task, s);
    }
  }

 private:
  struct State {
    int prev_subgoal = nn::kStartSubgoal;
    int sub_steps = 0;
    int prev_action = nn::kStartAction;
    int master_steps = 0;
    std::shared_ptr<const task::SubgoalTarget> ideal;  // ideal sub-policy's target (or null)
  };

  // Replays the master over the plan steps before the spawn and, if the
  // spawn lies inside a step, that step's sub-policy up to it.
  void Warm(Rollout& r, int i) {
    State& e = eps_[i];
    const expert::ExpertPath& path = r.spec(i).record->path;
    const std::vector<expert::PlanStep>& steps = r.spec(i).record->plan.steps;
    const int s = r.spec(i).spawn_index;
    int j = static_cast<int>(steps.size()) - 1;
    for (int k = 0; k < static_cast<int>(steps.size()); ++k)
      if (steps[k].start <= s && s < steps[k].end) {
        j = k;
        break;
      }
    const bool inside = s > steps[j].start;
    // kPreviousStep: the spawn's own step is not replayed, so the master
    // decides at the spawn as after the step before it.
    const int replayed = inside && cfg_.warm_start != WarmStart::kPreviousStep ? j + 1 : j;
    if (replayed > 0) {
      std::vector<int> poses;
      std::vector<int64_t> prev;
      for (int k = 0; k < replayed; ++k) {
        poses.push_back(steps[k].start);
        prev.push_back(k == 0 ? nn::kStartSubgoal : steps[k - 1].subgoal);
      }
      const nn::RecurrentOutput out = p_.master->Forward(
          q_.slice(0, i, i + 1), r.PathFeatures(i, poses).unsqueeze(0), Longs(prev).unsqueeze(0));
      hm_[i].copy_(out.hidden[0][0]);
      e.prev_subgoal = steps[replayed - 1].subgoal;
    }
    // Symmetric: the master chooses at the spawn itself.
    if (!inside || cfg_.warm_start != WarmStart::kSubgoalHint) return;
    StartSubgoal(r, i, steps[j].subgoal);
    if (cfg_.ideal_subpolicies) return;  // an ideal sub-policy has no state to warm
    std::vector<int> poses;
    std::vector<int64_t> prev;
    for (int k = steps[j].start; k < s; ++k) {
      poses.push_back(k);
      prev.push_back(k == steps[j].start ? nn::kStartAction : path.actions[k - 1]);
    }
    const SubgoalRun run = SubPolicyOf(r.subgoal(i));
    const nn::RecurrentOutput out = p_.subpolicies->task(run.task)->Forward(
        r.PathFeatures(i, poses).unsqueeze(0), Longs(prev).unsqueeze(0), Longs({run.argument}));
    hs_[i].copy_(out.hidden[0][0]);
    e.sub_steps = s - steps[j].start;
    e.prev_action = path.actions[s - 1];
  }

  void StartSubgoal(Rollout& r, int i, int subgoal) {
    State& e = eps_[i];
    r.OpenSubgoal(i, subgoal);
    e.prev_subgoal = subgoal;
    e.sub_steps = 0;
    e.prev_action = nn::kStartAction;
    hs_[i].zero_();
    if (cfg_.ideal_subpolicies && !r.subgoal_episode(i)) {
      const env::HouseWorld& w = *r.spec(i).world;
      task::SubgoalGoal g;
      g.subgoal = subgoal;
      g.start_room = w.house().RoomAt(r.pose(i).x, r.pose(i).z);
      e.ideal = nullptr;  // no target from here (e.g. the object is elsewhere): it stops
      if (g.start_room >= 0) {
        try {
          e.ideal = ideal_targets_.Get(w.nav(), g);
        } catch (const InputError&) {
        }
      }
    }
  }

  // A sub-policy's action `a` (-1: it reached its cap before acting): stop
  // ends the subgoal; a move steps the episode, and the subgoal ends at its
  // cap, the episode at its own.
  void SubpolicyAct(Rollout& r, int i, int a) {
    State& e = eps_[i];
    if (a < 0 || a == sim::kStop) {
      r.CloseSubgoal(i, a == sim::kStop);
      return;
    }
    const bool more = r.Act(i, a);
    ++e.sub_steps;
    e.prev_action = a;
    if (e.sub_steps >= cfg_.subgoal_max_actions) r.CloseSubgoal(i, false);
    if (!more) r.Finish(i, false);
  }

  void MasterStep(Rollout& r, const std::vector<int>& m) {
    std::vector<int64_t> prev;
    for (int i : m) prev.push_back(eps_[i].prev_subgoal);
    const torch::Tensor q = q_.index_select(0, Longs(std::vector<int64_t>(m.begin(), m.end())));
    const RecurrentStep st = StepRecurrent(r, m, &hm_, [&](const auto& feats, const auto& before) {
      return p_.master->Forward(q, feats.unsqueeze(1), Longs(prev).unsqueeze(1), before.unsqueeze(0));
    });
    const std::vector<int> choices =
        r.Choose(m, st.out.logits.select(1, 0), [&](int) { return cfg_.sample; });
    r.Emit(DecisionBatch::Model::kMaster, expert::Task::kAnswer, m, st.features, prev, {},
           st.before, st.out.logits.select(1, 0), st.out.value.select(1, 0), choices);
    for (size_t k = 0; k < m.size(); ++k) {
      State& e = eps_[m[k]];
      const int choice = choices[k];
      ++e.master_steps;
      if (choice == expert::kAnswerId) r.Finish(m[k], true);
      else if (e.master_steps > cfg_.max_master_steps) r.Finish(m[k], false);
      else StartSubgoal(r, m[k], choice);
    }
  }

  void SubpolicyStep(Rollout& r, expert::Task task, const std::vector<int>& s) {
    std::vector<int64_t> prev, args;
    for (int i : s) {
      prev.push_back(eps_[i].prev_action);
      args.push_back(SubPolicyOf(r.subgoal(i)).argument);
    }
    const torch::Tensor arg_t = Longs(args);
    const RecurrentStep st = StepRecurrent(r, s, &hs_, [&](const auto& feats, const auto& before) {
      return p_.subpolicies->task(task)->Forward(feats.unsqueeze(1), Longs(prev).unsqueeze(1),
                                                 arg_t, before.unsqueeze(0));
    });
    const nn::RecurrentOutput& out = st.out;
    const std::vector<int> choices = r.Choose(
        s, out.logits.select(1, 0),
        [&](int k) { return r.subgoal_episode(s[k]) ? cfg_.sample : cfg_.sample_subpolicies; },
        [&](int k) { return eps_[s[k]].sub_steps >= cfg_.subgoal_max_actions; });
    r.Emit(DecisionBatch::Model::kSubPolicy, task, s, st.features, prev, arg_t, st.before,
           out.logits.select(1, 0), out.value.select(1, 0), choices);
    for (size_t k = 0; k < s.size(); ++k) SubpolicyAct(r, s[k], choices[k]);
  }

  PolicyBundle p_;
  const ExecutorConfig& cfg_;
  std::vector<State> eps_;
  task::TargetCache ideal_targets_;
  torch::Tensor q_, hm_, hs_;
};

}  // namespace

std::unique_ptr<Agent> MakeNmcAgent(const LoadedAgent& agent, const ExecutorConfig& config) {
  return std::make_unique<NmcAgent>(agent, config);
}

}  // namespace nmc::agent
