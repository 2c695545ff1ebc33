#include "nmc/eval/executor.h"

#include <algorithm>
#include <functional>
#include <map>

#include "nmc/core/check.h"
#include "nmc/core/progress.h"
#include "nmc/core/rng.h"
#include "nmc/expert/lifting.h"

namespace nmc::eval {

const char* AgentName(AgentKind a) {
  switch (a) {
    case AgentKind::kNmc: return "nmc";
    case AgentKind::kPacman: return "pacman";
    case AgentKind::kRandom: return "random";
    case AgentKind::kOracle: return "oracle";
  }
  return "?";
}

const char* WarmStartName(WarmStart w) {
  switch (w) {
    case WarmStart::kNone: return "none";
    case WarmStart::kSymmetric: return "symmetric";
    case WarmStart::kSubgoalHint: return "subgoal-hint";
  }
  return "?";
}

AgentKind ParseAgent(const std::string& name, const std::string& field) {
  for (AgentKind a : {AgentKind::kNmc, AgentKind::kPacman, AgentKind::kRandom, AgentKind::kOracle})
    if (name == AgentName(a)) return a;
  ThrowInputError(field, "model", "'" + name + "' is not one of nmc, pacman, random, oracle");
}

Json ExecutorConfigToJson(const ExecutorConfig& c) {
  return {{"max_actions", c.max_actions},
          {"subgoal_max_actions", c.subgoal_max_actions},
          {"max_master_steps", c.max_master_steps},
          {"warm_start", WarmStartName(c.warm_start)},
          {"sample", c.sample},
          {"sample_subpolicies", c.sample_subpolicies},
          {"ideal_subpolicies", c.ideal_subpolicies},
          {"batch", c.batch},
          {"top_answers", c.top_answers},
          {"rewards", task::RewardConfigToJson(c.rewards)},
          {"seed", c.seed}};
}

ExecutorConfig ExecutorConfigFromJson(const JsonReader& r) {
  ExecutorConfig c;
  for (auto it = r.json().begin(); it != r.json().end(); ++it) {
    const std::string& k = it.key();
    const JsonReader f = r.Field(k);
    if (k == "warm_start") {
      const std::string w = f.GetString();
      bool found = false;
      for (WarmStart m : {WarmStart::kNone, WarmStart::kSymmetric, WarmStart::kSubgoalHint})
        if (w == WarmStartName(m)) {
          c.warm_start = m;
          found = true;
        }
      if (!found) f.Fail("'" + w + "' is not one of none, symmetric, subgoal-hint");
    } else if (k == "sample") c.sample = f.GetBool();
    else if (k == "sample_subpolicies") c.sample_subpolicies = f.GetBool();
    else if (k == "ideal_subpolicies") c.ideal_subpolicies = f.GetBool();
    else if (k == "seed") c.seed = f.GetUint64();
    else if (k == "rewards") c.rewards = task::RewardConfigFromJson(f);
    else {
      const int v = f.GetIntIn(1, k == "batch" ? 4096 : 100000);
      if (k == "max_actions") c.max_actions = v;
      else if (k == "subgoal_max_actions") c.subgoal_max_actions = v;
      else if (k == "max_master_steps") c.max_master_steps = v;
      else if (k == "batch") c.batch = v;
      else if (k == "top_answers") c.top_answers = v;
      else f.Fail("unknown executor setting");
    }
  }
  return c;
}

namespace {

torch::Tensor Longs(const std::vector<int64_t>& v) { return torch::tensor(v, torch::kLong); }

// One running episode.
struct Episode {
  const EpisodeSpec* spec = nullptr;
  Trace tr;
  bool done = false;
  int cap = 0;  // action cap of this episode
  Rng rng{1};
  // NMC.
  int subgoal = -1;  // running subgoal, -1: the master decides next
  int prev_subgoal = nn::kStartSubgoal;
  int sub_steps = 0;
  int prev_action = nn::kStartAction;
  int master_steps = 0;
  int span_start = 0;
  // PACMAN.
  int repeat_action = -1;
  int repeats = 0;
  // Oracle.
  int cursor = 0;
  int cursor_end = 0;
  // The task layer: a sub-policy episode or the EQA episode.
  task::SubgoalEpisode sub_task;
  task::EqaEpisode eqa_task;
  std::shared_ptr<const task::TargetDistance> distance;  // EQA episodes
  std::shared_ptr<const task::SubgoalTarget> ideal;      // ideal sub-policy's target (or null)

  const sim::Pose& pose() const { return tr.poses.back(); }
};

class ChunkRunner {
 public:
  ChunkRunner(AgentKind agent, const Agents& agents, train::FeatureExtractor* features,
              const ExecutorConfig& cfg, std::vector<Episode>* eps, int offset,
              const DecisionHook& hook)
      : agent_(agent), agents_(agents), fx_(features), cfg_(cfg), eps_(*eps), offset_(offset),
        hook_(hook) {}

  void Run() {
    Init();
    while (true) {
      bool any = false;
      for (const Episode& e : eps_) any |= !e.done;
      if (!any) break;
      switch (agent_) {
        case AgentKind::kNmc: NmcTick(); break;
        case AgentKind::kPacman: PacmanTick(); break;
        case AgentKind::kRandom: RandomTick(); break;
        case AgentKind::kOracle: OracleTick(); break;
      }
    }
  }

 private:
  void Init() {
    const int n = static_cast<int>(eps_.size());
    std::vector<std::string> texts;
    for (const Episode& e : eps_) texts.push_back(e.spec->record->question.text);
    if (agent_ == AgentKind::kNmc) {
      NMC_CHECK_MSG(agents_.policies && (agents_.policies->subpolicies || cfg_.ideal_subpolicies),
                    "NMC needs sub-policies");
      train::PolicyBundle& p = *agents_.policies;
      hs_ = torch::zeros({n, p.subpolicies ? p.subpolicies->config().hidden : 1});
      const bool need_master = std::any_of(eps_.begin(), eps_.end(),
                                           [](const Episode& e) { return e.spec->subgoal < 0; });
      if (need_master) {
        NMC_CHECK_MSG(p.master, "NMC needs a master policy");
        hm_ = torch::zeros({n, p.master->config().hidden});
        torch::Tensor tok, len;
        train::EncodeQuestions(p.vocab, texts, &tok, &len);
        q_ = p.master->EncodeQuestion(tok, len);
      }
    } else if (agent_ == AgentKind::kPacman) {
      NMC_CHECK_MSG(agents_.policies && agents_.policies->pacman, "PACMAN needs its model");
      train::PolicyBundle& p = *agents_.policies;
      hp_ = torch::zeros({n, p.pacman->config().hidden});
      torch::Tensor tok, len;
      train::EncodeQuestions(p.vocab, texts, &tok, &len);
      q_ = p.pacman->EncodeQuestion(tok, len);
    }
    for (int i = 0; i < n; ++i) {
      Episode& e = eps_[i];
      const expert::ExpertPath& path = e.spec->record->path;
      e.cursor = e.spec->spawn_index;
      e.cursor_end = path.size() - 1;
      if (e.spec->subgoal >= 0) {
        e.subgoal = e.spec->subgoal;
        const std::vector<expert::PlanStep>& steps = e.spec->record->plan.steps;
        if (e.spec->plan_step >= 0) {
          e.cursor_end = steps.at(e.spec->plan_step).end;
        } else {
          for (const expert::PlanStep& st : steps)
            if (st.subgoal == e.subgoal && st.start == e.spec->spawn_index) e.cursor_end = st.end;
        }
        NMC_CHECK_MSG(e.spec->target, "a sub-policy episode needs its target");
        e.sub_task = task::SubgoalEpisode(e.spec->target, cfg_.rewards, cfg_.subgoal_max_actions);
        e.sub_task.Reset(e.pose());
        continue;
      }
      e.eqa_task = task::EqaEpisode(e.spec->world->nav(),
                                    e.spec->distance ? e.spec->distance : e.distance, cfg_.rewards,
                                    cfg_.max_actions);
      e.eqa_task.Reset(e.pose());
      if (cfg_.warm_start == WarmStart::kNone || e.spec->spawn_index == 0) continue;
      if (agent_ == AgentKind::kNmc) WarmNmc(i);
      if (agent_ == AgentKind::kPacman) WarmPacman(i);
    }
  }

  torch::Tensor PathFeatures(const Episode& e, const std::vector<int>& pose_index) {
    std::vector<train::PoseQuery> q;
    for (int k : pose_index) q.push_back({e.spec->world, e.spec->record->path.poses[k]});
    return fx_->Features(q);
  }

  // Replays the master over the plan steps before the spawn and, if the
  // spawn lies inside a step, that step's sub-policy up to it.
  void WarmNmc(int i) {
    Episode& e = eps_[i];
    const expert::ExpertPath& path = e.spec->record->path;
    const std::vector<expert::PlanStep>& steps = e.spec->record->plan.steps;
    const int s = e.spec->spawn_index;
    int j = static_cast<int>(steps.size()) - 1;
    for (int k = 0; k < static_cast<int>(steps.size()); ++k)
      if (steps[k].start <= s && s < steps[k].end) {
        j = k;
        break;
      }
    const bool inside = s > steps[j].start;
    const int replayed = inside ? j + 1 : j;
    train::PolicyBundle& p = *agents_.policies;
    if (replayed > 0) {
      std::vector<int> poses;
      std::vector<int64_t> prev;
      for (int k = 0; k < replayed; ++k) {
        poses.push_back(steps[k].start);
        prev.push_back(k == 0 ? nn::kStartSubgoal : steps[k - 1].subgoal);
      }
      const nn::RecurrentOutput out = p.master->Forward(
          q_.slice(0, i, i + 1), PathFeatures(e, poses).unsqueeze(0), Longs(prev).unsqueeze(0));
      hm_[i].copy_(out.hidden[0][0]);
      e.prev_subgoal = steps[replayed - 1].subgoal;
    }
    // Symmetric: the master chooses at the spawn itself.
    if (!inside || cfg_.warm_start != WarmStart::kSubgoalHint) return;
    StartSubgoal(i, steps[j].subgoal);
    if (cfg_.ideal_subpolicies) return;  // an ideal sub-policy has no state to warm
    std::vector<int> poses;
    std::vector<int64_t> prev;
    for (int k = steps[j].start; k < s; ++k) {
      poses.push_back(k);
      prev.push_back(k == steps[j].start ? nn::kStartAction : path.actions[k - 1]);
    }
    int task, arg;
    train::SubgoalTaskArgument(e.subgoal, &task, &arg);
    const nn::RecurrentOutput out = p.subpolicies->task(task)->Forward(
        PathFeatures(e, poses).unsqueeze(0), Longs(prev).unsqueeze(0), Longs({arg}));
    hs_[i].copy_(out.hidden[0][0]);
    e.sub_steps = s - steps[j].start;
    e.prev_action = path.actions[s - 1];
  }

  // Replays the planner's decisions before the spawn.
  void WarmPacman(int i) {
    Episode& e = eps_[i];
    const expert::ExpertPath& path = e.spec->record->path;
    const int s = e.spec->spawn_index;
    train::PolicyBundle& p = *agents_.policies;
    const train::PacmanDecisions d =
        train::SplitPacman(path.actions, p.pacman->config().pacman_max_repeats);
    std::vector<int> poses;
    std::vector<int64_t> prev;
    for (size_t k = 0; k < d.plan_pose.size() && d.plan_pose[k] < s; ++k) {
      poses.push_back(d.plan_pose[k]);
      prev.push_back(k == 0 ? nn::kStartAction : d.plan_action[k - 1]);
    }
    if (!poses.empty()) {
      const nn::RecurrentOutput out = p.pacman->Plan(
          q_.slice(0, i, i + 1), PathFeatures(e, poses).unsqueeze(0), Longs(prev).unsqueeze(0));
      hp_[i].copy_(out.hidden[0][0]);
    }
    e.prev_action = path.actions[s - 1];
    // EQA's controller hand-off: inside a repeat of the expert's last planner
    // action, the controller decides first whether to go on repeating it.
    if (cfg_.warm_start == WarmStart::kSymmetric && !poses.empty()) {
      const int last = static_cast<int>(poses.size()) - 1;
      const int a = d.plan_action[last];
      const int reps = s - d.plan_pose[last];
      if (a != sim::kStop && reps >= 1 && reps < p.pacman->config().pacman_max_repeats) {
        e.repeat_action = a;
        e.repeats = reps;
      }
    }
  }

  void StartSubgoal(int i, int subgoal) {
    Episode& e = eps_[i];
    e.subgoal = subgoal;
    e.prev_subgoal = subgoal;
    e.sub_steps = 0;
    e.prev_action = nn::kStartAction;
    e.span_start = static_cast<int>(e.tr.actions.size());
    hs_[i].zero_();
    if (cfg_.ideal_subpolicies && e.spec->subgoal < 0) {
      const sim::House& h = e.spec->world->house();
      task::SubgoalGoal g;
      g.subgoal = subgoal;
      g.start_room = h.RoomAt(e.pose().x, e.pose().z);
      e.ideal = nullptr;  // no target from here (e.g. the object is elsewhere): it stops
      if (g.start_room >= 0) {
        try {
          e.ideal = ideal_targets_.Get(e.spec->world->nav(), g);
        } catch (const InputError&) {
        }
      }
    }
  }

  // Ideal sub-policies under the master: each acts by task::IdealAction.
  void IdealSubpolicyTick() {
    for (const int i : Active([](const Episode& e) { return e.subgoal >= 0; })) {
      Episode& e = eps_[i];
      SubpolicyAct(e, e.ideal ? task::IdealAction(*e.ideal, e.pose()) : sim::kStop);
    }
  }

  // A sub-policy's action `a` (-1: it reached its cap before acting): stop
  // ends the subgoal; a move steps the episode, and the subgoal ends at its
  // cap, the episode at its own.
  void SubpolicyAct(Episode& e, int a) {
    if (a < 0 || a == sim::kStop) {
      EndSubgoal(e, a == sim::kStop);
      return;
    }
    const bool more = Act(e, a);
    ++e.sub_steps;
    e.prev_action = a;
    if (e.sub_steps >= cfg_.subgoal_max_actions) EndSubgoal(e, false);
    if (!more) Finish(e, false);
  }

  void EndSubgoal(Episode& e, bool stopped) {
    e.tr.subgoals.push_back({e.subgoal, e.span_start, static_cast<int>(e.tr.actions.size())});
    e.subgoal = -1;
    if (e.spec->subgoal >= 0) Finish(e, stopped);
  }

  void Finish(Episode& e, bool stopped) {
    if (e.done) return;
    if (e.subgoal >= 0 && e.spec->subgoal < 0) {
      e.tr.subgoals.push_back({e.subgoal, e.span_start, static_cast<int>(e.tr.actions.size())});
      e.subgoal = -1;
    }
    e.done = true;
    e.tr.stopped = stopped;
    if (e.spec->subgoal >= 0) {
      if (stopped && !e.sub_task.done()) e.tr.rewards.push_back(e.sub_task.Step(sim::kStop).reward);
      e.tr.success = e.sub_task.success();
    }
  }

  // Takes a movement action; false once the episode's cap is reached.
  // Steps the episode's task (its reward goes into the trace).
  bool Act(Episode& e, int a) {
    const bool sub = e.spec->subgoal >= 0;
    const task::TaskStep st = sub ? e.sub_task.Step(a) : e.eqa_task.Step(a);
    if (st.collided) e.tr.collisions.push_back(static_cast<int>(e.tr.actions.size()));
    e.tr.actions.push_back(a);
    e.tr.poses.push_back(sub ? e.sub_task.pose() : e.eqa_task.pose());
    e.tr.rewards.push_back(st.reward);
    return !st.done && static_cast<int>(e.tr.actions.size()) < e.cap;
  }

  // The choice of each of `rows` from its row of `logits` [n, C]: argmax
  // (the first maximum), or a draw from the softmax where sample(k); -1
  // where skip(k). One softmax for the whole batch: per-row tensor calls
  // cost more than the policy's step.
  std::vector<int> ChooseBatch(const std::vector<int>& rows, const torch::Tensor& logits,
                               const std::function<bool(int)>& sample,
                               const std::function<bool(int)>& skip = nullptr) {
    const torch::Tensor lg = logits.contiguous();
    const int C = static_cast<int>(lg.size(1));
    const float* ld = lg.data_ptr<float>();
    torch::Tensor pr;
    const float* pd = nullptr;
    std::vector<int> out(rows.size(), -1);
    for (size_t k = 0; k < rows.size(); ++k) {
      if (skip && skip(static_cast<int>(k))) continue;
      const float* row = ld + k * C;
      if (!sample(static_cast<int>(k))) {
        out[k] = static_cast<int>(std::max_element(row, row + C) - row);
        continue;
      }
      if (!pd) {
        pr = torch::softmax(lg, 1).contiguous();
        pd = pr.data_ptr<float>();
      }
      out[k] = eps_[rows[k]].rng.Categorical(std::vector<double>(pd + k * C, pd + (k + 1) * C));
    }
    return out;
  }

  torch::Tensor CurrentFeatures(const std::vector<int>& idx) {
    std::vector<train::PoseQuery> q;
    for (int i : idx) q.push_back({eps_[i].spec->world, eps_[i].pose()});
    return fx_->Features(q);
  }

  std::vector<int> Active(const std::function<bool(const Episode&)>& pred) {
    std::vector<int> out;
    for (int i = 0; i < static_cast<int>(eps_.size()); ++i)
      if (!eps_[i].done && pred(eps_[i])) out.push_back(i);
    return out;
  }

  // Sends one batched decision to the hook (if any). `logits` [n, C];
  // `value` [n] or undefined.
  void Emit(DecisionBatch::Model model, int task, const std::vector<int>& rows,
            const torch::Tensor& features, const std::vector<int64_t>& prev,
            const torch::Tensor& argument, const torch::Tensor& hidden_before,
            const torch::Tensor& logits, const torch::Tensor& value,
            const std::vector<int>& choices) {
    if (!hook_) return;
    DecisionBatch b;
    b.model = model;
    b.task = task;
    for (int i : rows) {
      b.episodes.push_back(offset_ + i);
      b.action_index.push_back(static_cast<int>(eps_[i].tr.actions.size()));
    }
    b.features = features;
    b.prev = Longs(prev);
    b.argument = argument;
    b.hidden = hidden_before;
    b.log_probs = torch::log_softmax(logits, 1);
    b.entropy = -(b.log_probs.exp() * b.log_probs).sum(1);
    b.value = value;
    b.choices = choices;
    hook_(b);
  }

  // One step of a question-conditioned recurrent model (the master or
  // PACMAN's planner) for episodes `rows`: step(question, image, prev, h0)
  // over their current frames; their rows of `hidden` are updated. The
  // features and the state before go to *features and *before.
  template <typename Step>
  nn::RecurrentOutput QuestionStep(const std::vector<int>& rows, const std::vector<int64_t>& prev,
                                   torch::Tensor* hidden, Step step, torch::Tensor* features,
                                   torch::Tensor* before) {
    const torch::Tensor idx = Longs(std::vector<int64_t>(rows.begin(), rows.end()));
    *features = CurrentFeatures(rows);
    *before = hidden->index_select(0, idx);
    nn::RecurrentOutput out =
        step(q_.index_select(0, idx), features->unsqueeze(1), Longs(prev).unsqueeze(1),
             before->unsqueeze(0));
    hidden->index_copy_(0, idx, out.hidden[0]);
    return out;
  }

  void NmcTick() {
    train::PolicyBundle& p = *agents_.policies;
    const std::vector<int> m = Active([](const Episode& e) { return e.subgoal < 0; });
    if (!m.empty()) {
      std::vector<int64_t> prev;
      for (int i : m) prev.push_back(eps_[i].prev_subgoal);
      torch::Tensor feats, before;
      const nn::RecurrentOutput out = QuestionStep(
          m, prev, &hm_, [&](auto&&... a) { return p.master->Forward(a...); }, &feats, &before);
      const std::vector<int> choices =
          ChooseBatch(m, out.logits.select(1, 0), [&](int) { return cfg_.sample; });
      Emit(DecisionBatch::Model::kMaster, -1, m, feats, prev, {}, before,
           out.logits.select(1, 0), out.value.select(1, 0), choices);
      for (size_t k = 0; k < m.size(); ++k) {
        Episode& e = eps_[m[k]];
        const int choice = choices[k];
        ++e.master_steps;
        if (choice == expert::kAnswerId) Finish(e, true);
        else if (e.master_steps > cfg_.max_master_steps) Finish(e, false);
        else StartSubgoal(m[k], choice);
      }
    }
    if (cfg_.ideal_subpolicies) {
      IdealSubpolicyTick();
      return;
    }
    for (int task = 0; task < nn::kNumSubTasks; ++task) {
      const std::vector<int> s = Active([&](const Episode& e) {
        if (e.subgoal < 0) return false;
        int t, a;
        train::SubgoalTaskArgument(e.subgoal, &t, &a);
        return t == task;
      });
      if (s.empty()) continue;
      std::vector<int64_t> rows(s.begin(), s.end()), prev, args;
      for (int i : s) {
        int t, a;
        train::SubgoalTaskArgument(eps_[i].subgoal, &t, &a);
        prev.push_back(eps_[i].prev_action);
        args.push_back(a);
      }
      const torch::Tensor idx = Longs(rows);
      const torch::Tensor feats = CurrentFeatures(s);
      const torch::Tensor before = hs_.index_select(0, idx);
      const torch::Tensor arg_t = Longs(args);
      const nn::RecurrentOutput out = p.subpolicies->task(task)->Forward(
          feats.unsqueeze(1), Longs(prev).unsqueeze(1), arg_t, before.unsqueeze(0));
      hs_.index_copy_(0, idx, out.hidden[0]);
      const std::vector<int> choices = ChooseBatch(
          s, out.logits.select(1, 0),
          [&](int k) { return eps_[s[k]].spec->subgoal >= 0 ? cfg_.sample : cfg_.sample_subpolicies; },
          [&](int k) { return eps_[s[k]].sub_steps >= cfg_.subgoal_max_actions; });
      Emit(DecisionBatch::Model::kSubPolicy, task, s, feats, prev, arg_t, before,
           out.logits.select(1, 0), out.value.select(1, 0), choices);
      for (size_t k = 0; k < s.size(); ++k) SubpolicyAct(eps_[s[k]], choices[k]);
    }
  }

  void PacmanTick() {
    train::PolicyBundle& p = *agents_.policies;
    const int max_repeats = p.pacman->config().pacman_max_repeats;
    std::vector<bool> acted(eps_.size(), false);
    const std::vector<int> c = Active([&](const Episode& e) {
      return e.repeat_action >= 0 && e.repeats < max_repeats;
    });
    if (!c.empty()) {
      std::vector<int64_t> rows(c.begin(), c.end()), action;
      for (int i : c) action.push_back(eps_[i].repeat_action);
      const torch::Tensor idx = Longs(rows);
      const torch::Tensor feats = CurrentFeatures(c);
      const torch::Tensor state = hp_.index_select(0, idx);
      const torch::Tensor logits = p.pacman->Control(feats, Longs(action), state);
      const std::vector<int> choices = ChooseBatch(c, logits, [&](int) { return cfg_.sample; });
      Emit(DecisionBatch::Model::kController, -1, c, feats, action, {}, state, logits, {}, choices);
      for (size_t k = 0; k < c.size(); ++k) {
        Episode& e = eps_[c[k]];
        if (choices[k] == nn::kControllerStop) {
          e.repeat_action = -1;
          continue;
        }
        acted[c[k]] = true;
        ++e.repeats;
        if (!Act(e, e.repeat_action)) Finish(e, false);
      }
    }
    const std::vector<int> pl = Active([&](const Episode& e) {
      return !acted[&e - eps_.data()];
    });
    if (pl.empty()) return;
    std::vector<int64_t> prev;
    for (int i : pl) prev.push_back(eps_[i].prev_action);
    torch::Tensor feats, before;
    const nn::RecurrentOutput out = QuestionStep(
        pl, prev, &hp_, [&](auto&&... a) { return p.pacman->Plan(a...); }, &feats, &before);
    const std::vector<int> choices =
        ChooseBatch(pl, out.logits.select(1, 0), [&](int) { return cfg_.sample; });
    Emit(DecisionBatch::Model::kPlanner, -1, pl, feats, prev, {}, before, out.logits.select(1, 0),
         out.value.select(1, 0), choices);
    for (size_t k = 0; k < pl.size(); ++k) {
      Episode& e = eps_[pl[k]];
      const int a = choices[k];
      if (a == sim::kStop) {
        Finish(e, true);
        continue;
      }
      e.repeat_action = a;
      e.repeats = 1;
      e.prev_action = a;
      if (!Act(e, a)) Finish(e, false);
    }
  }

  // Uniform over the four actions, stop included (paper sec. 4).
  void RandomTick() {
    for (Episode& e : eps_) {
      if (e.done) continue;
      const int a = e.rng.UniformInt(0, nn::kNumActions - 1);
      if (a == sim::kStop) {
        Stop(e);
        continue;
      }
      if (!Act(e, a)) Stop(e, false);
    }
  }

  // The expert's actions from the spawn to the end of the path (or of the
  // plan step, for a sub-policy episode).
  void OracleTick() {
    for (Episode& e : eps_) {
      if (e.done) continue;
      if (e.cursor >= e.cursor_end) {
        Stop(e);
        continue;
      }
      const int a = e.spec->record->path.actions[e.cursor++];
      if (!Act(e, a)) Stop(e, false);
    }
  }

  // Ends a random or oracle episode (closing a sub-policy episode's span).
  void Stop(Episode& e, bool stopped = true) {
    if (e.spec->subgoal >= 0 && e.subgoal >= 0) {
      EndSubgoal(e, stopped);
      return;
    }
    Finish(e, stopped);
  }

  AgentKind agent_;
  const Agents& agents_;
  train::FeatureExtractor* fx_;
  const ExecutorConfig& cfg_;
  std::vector<Episode>& eps_;
  int offset_;  // index of eps_[0] in RunEpisodes' specs
  const DecisionHook& hook_;
  task::TargetCache ideal_targets_;
  torch::Tensor q_, hm_, hs_, hp_;
};

}  // namespace

std::vector<Trace> RunEpisodes(AgentKind agent, const std::vector<EpisodeSpec>& specs,
                               const Agents& agents, train::FeatureExtractor* features,
                               const ExecutorConfig& cfg, bool progress,
                               const DecisionHook& hook) {
  torch::NoGradGuard no_grad;
  // EQA episodes without a target distance share one per question.
  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>> dist;
  std::vector<Trace> traces;
  ProgressBar bar(std::string("episodes ") + AgentName(agent), static_cast<int64_t>(specs.size()),
                  progress);
  for (size_t c0 = 0; c0 < specs.size(); c0 += cfg.batch) {
    const size_t c1 = std::min(specs.size(), c0 + cfg.batch);
    std::vector<Episode> eps(c1 - c0);
    for (size_t i = c0; i < c1; ++i) {
      Episode& e = eps[i - c0];
      const EpisodeSpec& s = specs[i];
      NMC_CHECK(s.record && s.world);
      NMC_CHECK(s.spawn_index >= 0 && s.spawn_index < s.record->path.size());
      NMC_CHECK_MSG(!(s.use_spawn_pose && agent == AgentKind::kOracle),
                    "the oracle follows the expert path; it has no path from a free spawn");
      e.spec = &s;
      e.rng = Rng(DeriveSeed(cfg.seed, static_cast<uint64_t>(i)));
      e.cap = s.subgoal >= 0 ? cfg.subgoal_max_actions : cfg.max_actions;
      e.tr.agent = AgentName(agent);
      e.tr.question_id = s.record->question.id;
      e.tr.house = s.record->question.house;
      e.tr.question = s.record->question.text;
      e.tr.truth = s.record->question.answer;
      e.tr.k = s.k;
      e.tr.spawn_index = s.spawn_index;
      e.tr.subgoal = s.subgoal;
      e.tr.poses.push_back(s.use_spawn_pose ? s.spawn_pose : s.record->path.poses[s.spawn_index]);
      if (s.subgoal < 0 && !s.distance) {
        auto& d = dist[s.record];
        if (!d) d = std::make_shared<const task::TargetDistance>(s.world->nav(), *s.record);
        e.distance = d;
      }
    }
    ChunkRunner(agent, agents, features, cfg, &eps, static_cast<int>(c0), hook).Run();
    for (Episode& e : eps) traces.push_back(std::move(e.tr));
    bar.Add(static_cast<int64_t>(c1 - c0));
  }
  bar.Finish();
  if (agents.vqa) AnswerEpisodes(specs, *agents.vqa, features, cfg.top_answers, &traces);
  return traces;
}

void AnswerEpisodes(const std::vector<EpisodeSpec>& specs, train::VqaBundle& vqa,
                    train::FeatureExtractor* features, int top_answers,
                    std::vector<Trace>* traces) {
  NMC_CHECK(specs.size() == traces->size());
  torch::NoGradGuard no_grad;
  vqa.model->eval();
  const int frames = vqa.model->config().frames;
  const int n = static_cast<int>(specs.size());
  if (n == 0) return;
  std::vector<train::PoseQuery> queries;
  std::vector<std::string> texts;
  for (int i = 0; i < n; ++i) {
    Trace& t = (*traces)[i];
    const expert::ExpertPath& path = specs[i].record->path;
    // The expert path before the spawn, then the episode.
    std::vector<sim::Pose> seen(path.poses.begin(), path.poses.begin() + specs[i].spawn_index);
    seen.insert(seen.end(), t.poses.begin(), t.poses.end());
    t.answer_poses.clear();
    for (int k = 0; k < frames; ++k) {
      const int idx = std::max(0, static_cast<int>(seen.size()) - frames + k);
      t.answer_poses.push_back(seen[idx]);
      queries.push_back({specs[i].world, seen[idx]});
    }
    texts.push_back(t.question);
  }
  torch::Tensor tok, len;
  train::EncodeQuestions(vqa.vocab, texts, &tok, &len);
  const torch::Tensor feats = features->Features(queries).view({n, frames, -1});
  const torch::Tensor probs = torch::softmax(vqa.model->Forward(feats, tok, len).logits, 1);
  const int keep = std::min<int>(top_answers, vqa.answers.size());
  const auto top = probs.topk(keep, 1);
  const torch::Tensor top_p = std::get<0>(top), top_i = std::get<1>(top);
  for (int i = 0; i < n; ++i) {
    Trace& t = (*traces)[i];
    t.top_answers.clear();
    for (int k = 0; k < keep; ++k)
      t.top_answers.push_back({vqa.answers.Answer(static_cast<int>(top_i[i][k].item<int64_t>())),
                               top_p[i][k].item<double>()});
    t.answer = t.top_answers.front().first;
    const int truth = vqa.answers.Id(t.truth);
    t.truth_rank = truth < 0 ? 0 : 1 + (probs[i] > probs[i][truth]).sum().item<int64_t>();
  }
}

}  // namespace nmc::eval
