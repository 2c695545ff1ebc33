// NMC (paper sec. 3): the master picks a subgoal, its sub-policy acts until
// it stops or reaches its cap, then the master decides again; answer ends
// the episode. In sub-policy episodes only the spec's sub-policy runs.
#include <algorithm>

#include "nmc/agent/decompose.h"
#include "nmc/agent/registry.h"
#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/teacher.h"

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
    std::vector<int> all(n);
    for (int i = 0; i < n; ++i) all[i] = i;
    Start(r, all);
  }

  void Start(Rollout& r, const std::vector<int>& rows) override {
    std::vector<int64_t> eqa;
    for (int i : rows) {
      eps_[i] = State();
      hs_[i].zero_();
      if (!r.subgoal_episode(i)) eqa.push_back(i);
    }
    if (eqa.empty()) return;
    EncodeMasterQuestions(r, eqa);
    for (int64_t i : eqa) {
      hm_[i].zero_();
      if (cfg_.warm_start == WarmStart::kNone || r.spec(i).spawn_index == 0) continue;
      Warm(r, static_cast<int>(i));
    }
  }

  Json SaveEpisode(const Rollout& r, int i) const override {
    const State& e = eps_[i];
    Json j = {{"prev_subgoal", e.prev_subgoal}, {"sub_steps", e.sub_steps},
              {"prev_action", e.prev_action}, {"master_steps", e.master_steps},
              {"hs", Row(hs_, i)}};
    if (!r.subgoal_episode(i)) {
      j["hm"] = Row(hm_, i);
      j["q"] = Row(q_, i);  // as encoded in its batch (a batch of one may differ in the last bit)
    }
    return j;
  }

  void LoadEpisode(Rollout& r, int i, const Json& saved) override {
    const JsonReader j(saved, "NMC agent state of episode " + std::to_string(i));
    State& e = eps_[i];
    e = State();
    e.prev_subgoal = j.Int32("prev_subgoal");
    e.sub_steps = j.Int32("sub_steps");
    e.prev_action = j.Int32("prev_action");
    e.master_steps = j.Int32("master_steps");
    SetRow(&hs_, i, saved.at("hs"));
    if (!r.subgoal_episode(i)) {
      NMC_CHECK_MSG(q_.defined(), "LoadEpisode before Init");
      SetRow(&hm_, i, saved.at("hm"));
      SetRow(&q_, i, saved.at("q"));
    }
    if (cfg_.ideal_subpolicies && !r.subgoal_episode(i) && r.subgoal(i) >= 0)
      e.ideal = IdealTarget(r, i, r.subgoal(i), r.trace(i).poses[r.span_start(i)]);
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
    std::shared_ptr<const task::QuestionGoal> goal;    // the expert master's goal (or null)
  };

  // The expert master's subgoal for EQA episode `i` where it stands
  // (ExecutorConfig::expert_master); answer where the planner finds no path.
  int ExpertMasterChoice(Rollout& r, int i) {
    State& e = eps_[i];
    if (!e.goal)
      e.goal = std::make_shared<task::QuestionGoal>(r.spec(i).world->nav(), *r.spec(i).record,
                                                    /*facing=*/false);
    const int s = task::MasterExpertSubgoal(*e.goal, cfg_.expert_planner, r.pose(i));
    return s < 0 ? expert::kAnswerId : s;
  }

  // The master's question encodings (and a zero state) for EQA episodes
  // `rows` of `r`, allocated on first use.
  void EncodeMasterQuestions(Rollout& r, const std::vector<int64_t>& rows) {
    NMC_CHECK_MSG(p_.master, "NMC needs a master policy");
    if (!hm_.defined()) hm_ = torch::zeros({r.size(), p_.master->config().hidden});
    std::vector<std::string> texts;
    for (int64_t i : rows) texts.push_back(r.spec(static_cast<int>(i)).record->question.text);
    torch::Tensor tok, len;
    EncodeQuestions(p_.vocab, texts, &tok, &len);
    const torch::Tensor q = p_.master->EncodeQuestion(tok, len);
    if (!q_.defined()) q_ = torch::zeros({r.size(), q.size(1)});
    q_.index_copy_(0, Longs(rows), q);
  }

  static Json Row(const torch::Tensor& t, int i) {
    const torch::Tensor row = t[i].contiguous();
    return std::vector<float>(row.data_ptr<float>(), row.data_ptr<float>() + row.numel());
  }
  static void SetRow(torch::Tensor* t, int i, const Json& v) {
    const std::vector<float> x = v.get<std::vector<float>>();
    NMC_CHECK_MSG(static_cast<int64_t>(x.size()) == t->size(1),
                  "a saved state row of " << x.size() << " values, not " << t->size(1));
    (*t)[i].copy_(torch::tensor(x));
  }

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
    if (cfg_.ideal_subpolicies && !r.subgoal_episode(i)) e.ideal = IdealTarget(r, i, subgoal, r.pose(i));
  }

  // The ideal sub-policy's target of `subgoal` called at `from` (null: no
  // target from there, e.g. the object is elsewhere: it stops).
  std::shared_ptr<const task::SubgoalTarget> IdealTarget(Rollout& r, int i, int subgoal,
                                                         const sim::Pose& from) {
    const env::HouseWorld& w = *r.spec(i).world;
    task::SubgoalGoal g;
    g.subgoal = subgoal;
    g.start_room = w.house().RoomAt(from.x, from.z);
    if (g.start_room < 0) return nullptr;
    try {
      return ideal_targets_.Get(w.nav(), g);
    } catch (const InputError&) {
      return nullptr;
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
    e.prev_action = p_.subpolicies ? nn::PrevActionToken(p_.subpolicies->config(), a, r.blocked(i)) : a;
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
    std::vector<int> choices =
        r.Choose(m, st.out.logits.select(1, 0), [&](int) { return cfg_.sample; });
    for (size_t k = 0; k < m.size(); ++k) {  // DAgger's mixture, or the expert master
      choices[k] = r.MixExpert(m[k], DecisionBatch::Model::kMaster, choices[k]);
      if (cfg_.expert_master) choices[k] = ExpertMasterChoice(r, m[k]);
    }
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
    std::vector<int> choices = r.Choose(
        s, out.logits.select(1, 0),
        [&](int k) { return r.subgoal_episode(s[k]) ? cfg_.sample : cfg_.sample_subpolicies; },
        [&](int k) { return eps_[s[k]].sub_steps >= cfg_.subgoal_max_actions; });
    for (size_t k = 0; k < s.size(); ++k)  // DAgger's mixture, in sub-policy episodes
      if (r.subgoal_episode(s[k]))
        choices[k] = r.MixExpert(s[k], DecisionBatch::Model::kSubPolicy, choices[k]);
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
