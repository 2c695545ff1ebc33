// EQA's PACMAN (the paper's flat baseline): the planner GRU picks an
// action; after each step of it the controller decides whether to repeat
// it (at most pacman_max_repeats times) or to hand back to the planner.
#include "nmc/agent/decompose.h"
#include "nmc/agent/registry.h"
#include "nmc/core/check.h"

namespace nmc::agent {
namespace {

class PacmanAgent : public Agent {
 public:
  PacmanAgent(const LoadedAgent& agent, const ExecutorConfig& cfg) : p_(agent.policies), cfg_(cfg) {}

  void Init(Rollout& r) override {
    NMC_CHECK_MSG(p_.pacman, "PACMAN needs its model");
    const int n = r.size();
    eps_.assign(n, State());
    hp_ = torch::zeros({n, p_.pacman->config().hidden});
    torch::Tensor tok, len;
    EncodeQuestions(p_.vocab, r.QuestionTexts(), &tok, &len);
    q_ = p_.pacman->EncodeQuestion(tok, len);
    for (int i = 0; i < n; ++i) {
      if (r.subgoal_episode(i)) continue;
      if (cfg_.warm_start == WarmStart::kNone || r.spec(i).spawn_index == 0) continue;
      Warm(r, i);
    }
  }

  void Tick(Rollout& r, const std::vector<int>& active) override {
    const int max_repeats = p_.pacman->config().pacman_max_repeats;
    std::vector<bool> acted(r.size(), false);
    std::vector<int> c;
    for (int i : active)
      if (eps_[i].repeat_action >= 0 && eps_[i].repeats < max_repeats) c.push_back(i);
    if (!c.empty()) {
      std::vector<int64_t> rows(c.begin(), c.end()), action;
      for (int i : c)  // the action repeated, or kBlockedForward if the walls stopped it
        action.push_back(nn::PrevActionToken(p_.pacman->config(), eps_[i].repeat_action, r.blocked(i)));
      const torch::Tensor idx = Longs(rows);
      const torch::Tensor feats = r.Features(c);
      const torch::Tensor state = hp_.index_select(0, idx);
      const torch::Tensor logits = p_.pacman->Control(feats, Longs(action), state);
      std::vector<int> choices = r.Choose(c, logits, [&](int) { return cfg_.sample; });
      for (size_t k = 0; k < c.size(); ++k)  // DAgger's mixture
        choices[k] = r.MixExpert(c[k], DecisionBatch::Model::kController, choices[k],
                                 eps_[c[k]].repeat_action);
      r.Emit(DecisionBatch::Model::kController, expert::Task::kAnswer, c, feats, action, {}, state,
             logits, {}, choices);
      for (size_t k = 0; k < c.size(); ++k) {
        State& e = eps_[c[k]];
        if (choices[k] == nn::kControllerStop) {
          e.repeat_action = -1;
          continue;
        }
        acted[c[k]] = true;
        ++e.repeats;
        const bool more = r.Act(c[k], e.repeat_action);
        e.prev_action = nn::PrevActionToken(p_.pacman->config(), e.repeat_action, r.blocked(c[k]));
        if (!more) r.Finish(c[k], false);
      }
    }
    const std::vector<int> pl = r.Active([&](int i) { return !acted[i]; });
    if (pl.empty()) return;
    std::vector<int64_t> prev;
    for (int i : pl) prev.push_back(eps_[i].prev_action);
    const torch::Tensor q = q_.index_select(0, Longs(std::vector<int64_t>(pl.begin(), pl.end())));
    const RecurrentStep st = StepRecurrent(r, pl, &hp_, [&](const auto& feats, const auto& before) {
      return p_.pacman->Plan(q, feats.unsqueeze(1), Longs(prev).unsqueeze(1), before.unsqueeze(0));
    });
    std::vector<int> choices =
        r.Choose(pl, st.out.logits.select(1, 0), [&](int) { return cfg_.sample; });
    for (size_t k = 0; k < pl.size(); ++k)  // DAgger's mixture
      choices[k] = r.MixExpert(pl[k], DecisionBatch::Model::kPlanner, choices[k]);
    r.Emit(DecisionBatch::Model::kPlanner, expert::Task::kAnswer, pl, st.features, prev, {},
           st.before, st.out.logits.select(1, 0), st.out.value.select(1, 0), choices);
    for (size_t k = 0; k < pl.size(); ++k) {
      State& e = eps_[pl[k]];
      const int a = choices[k];
      if (a == sim::kStop) {
        r.Finish(pl[k], true);
        continue;
      }
      e.repeat_action = a;
      e.repeats = 1;
      const bool more = r.Act(pl[k], a);
      e.prev_action = nn::PrevActionToken(p_.pacman->config(), a, r.blocked(pl[k]));
      if (!more) r.Finish(pl[k], false);
    }
  }

 private:
  struct State {
    int prev_action = nn::kStartAction;
    int repeat_action = -1;  // the action the controller may repeat (-1: none)
    int repeats = 0;
  };

  // Replays the planner's decisions before the spawn.
  void Warm(Rollout& r, int i) {
    State& e = eps_[i];
    const expert::ExpertPath& path = r.spec(i).record->path;
    const int s = r.spec(i).spawn_index;
    const PacmanDecisions d = SplitPacman(path.actions, p_.pacman->config().pacman_max_repeats);
    std::vector<int> poses;
    std::vector<int64_t> prev;
    for (size_t k = 0; k < d.plan_pose.size() && d.plan_pose[k] < s; ++k) {
      poses.push_back(d.plan_pose[k]);
      prev.push_back(k == 0 ? nn::kStartAction : d.plan_action[k - 1]);
    }
    if (!poses.empty()) {
      const nn::RecurrentOutput out = p_.pacman->Plan(
          q_.slice(0, i, i + 1), r.PathFeatures(i, poses).unsqueeze(0), Longs(prev).unsqueeze(0));
      hp_[i].copy_(out.hidden[0][0]);
    }
    e.prev_action = path.actions[s - 1];
    // EQA's controller hand-off: inside a repeat of the expert's last planner
    // action, the controller decides first whether to go on repeating it.
    const bool symmetric =
        cfg_.warm_start == WarmStart::kSymmetric || cfg_.warm_start == WarmStart::kPreviousStep;
    if (symmetric && !poses.empty()) {
      const int last = static_cast<int>(poses.size()) - 1;
      const int a = d.plan_action[last];
      const int reps = s - d.plan_pose[last];
      if (a != sim::kStop && reps >= 1 && reps < p_.pacman->config().pacman_max_repeats) {
        e.repeat_action = a;
        e.repeats = reps;
      }
    }
  }

  PolicyBundle p_;
  const ExecutorConfig& cfg_;
  std::vector<State> eps_;
  torch::Tensor q_, hp_;
};

}  // namespace

std::unique_ptr<Agent> MakePacmanAgent(const LoadedAgent& agent, const ExecutorConfig& config) {
  return std::make_unique<PacmanAgent>(agent, config);
}

}  // namespace nmc::agent
