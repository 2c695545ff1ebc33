// The batched-agent interface (docs/architecture.md, "How to add an
// agent"). The executor (agent/executor.h) steps a batch of episodes
// together; an Agent decides for all of them, one tick at a time, through
// the Rollout that owns the episodes (poses, traces, the task layer's
// steps, random streams, features, the decision hook). Each agent owns its
// own recurrent and per-episode state, so adding a baseline is one file
// with a class like the ones below and one line in agent/registry.cc.
#ifndef NMC_AGENT_AGENT_H_
#define NMC_AGENT_AGENT_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nmc/agent/episodes.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/core/rng.h"
#include "nmc/task/eqa_task.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/trace.h"

namespace nmc::agent {

// How the recurrent states are warmed along the expert path before the
// spawn (EQA runs them teacher-forced up to it).
enum class WarmStart : int {
  kNone = 0,     // start from zero states at the spawn
  // Both agents teacher-forced up to the spawn; NMC's master then chooses
  // the subgoal at the spawn itself; PACMAN gets EQA's controller hand-off
  // (inside a repeat of the expert's action, the controller decides first).
  kSymmetric,
  // NMC is handed the expert's current subgoal (and its sub-policy's state)
  // when the spawn falls inside a plan step; PACMAN's planner decides at the
  // spawn. This flatters NMC; kept for comparison with earlier tables.
  kSubgoalHint,
  // As kSymmetric, but at a spawn inside a plan step NMC's master is
  // replayed only through the steps before it and decides at the spawn with
  // the previous step's subgoal as its input (kStartSubgoal inside the
  // first step), as master BC's mid-step decision points look
  // (BcConfig::master_mid_step_points). kSymmetric replays the spawn's own
  // step too, which tells the master that step is done. PACMAN as kSymmetric.
  kPreviousStep,
};
// "none", "symmetric", "subgoal-hint", "previous-step".
const EnumNames<WarmStart>& WarmStartNames();
const char* WarmStartName(WarmStart w);

struct ExpertQuery;  // below DecisionBatch

struct ExecutorConfig {
  int max_actions = 100;         // per episode (EQA: 100)
  int subgoal_max_actions = 50;  // a sub-policy's cap before the master decides again
  int max_master_steps = 30;     // master decisions per episode
  WarmStart warm_start = WarmStart::kPreviousStep;  // see WarmStart
  // Sample the top-level policy (NMC's master, a sub-policy in sub-policy
  // episodes, PACMAN's planner and controller) instead of argmax.
  bool sample = false;
  bool sample_subpolicies = false;  // sample the sub-policies under NMC's master too
  // NMC's master runs on ideal sub-policies (task::IdealAction on the
  // subgoal's target from the room it is called in) instead of the learnt
  // ones: the paper's "perfect sub-policies", for tests and ablations.
  bool ideal_subpolicies = false;
  // NMC's master is replaced by the expert master, DAgger's master label
  // (task::MasterExpertSubgoal: the first subgoal of the lifted planner path
  // from the agent's pose to the question's goal; answer where no path is
  // found). It plans on the house's map: a ceiling, not an agent.
  bool expert_master = false;
  // The planner the expert master plans with: the dataset's
  // (DatasetConfig::planner). Not a setting: the commands set it.
  expert::PlannerConfig expert_planner;
  int batch = 64;                // episodes stepped together
  int top_answers = 5;           // answers (with probabilities) kept in a trace
  task::RewardConfig rewards;    // the task layer's rewards recorded in traces
  uint64_t seed = 1;             // random agent and sampling
  // DAgger's mixture (train/dagger.h): each choice of the policy being
  // trained is replaced, with probability expert_mix (drawn from the
  // episode's stream), by expert(query): a sub-policy's in a sub-policy
  // episode, NMC's master's in an EQA episode (its sub-policies act as they
  // are), PACMAN's planner's and controller's. Not settings (train dagger
  // sets them): the decision hook then sees the choice taken, not one the
  // policy drew. `expert` is called from the thread running the batch.
  double expert_mix = 0;
  std::function<int(const ExpertQuery&)> expert;
};
const FieldTable<ExecutorConfig>& ExecutorConfigFields();
Json ExecutorConfigToJson(const ExecutorConfig& c);
ExecutorConfig ExecutorConfigFromJson(const JsonReader& r);

// One batched model decision, as an agent took it: what training needs to
// recompute it with gradients (inputs, the state before it) and what the
// policy said (log-probabilities, values, entropies).
struct DecisionBatch {
  enum class Model : int { kMaster = 0, kSubPolicy, kPlanner, kController };
  Model model = Model::kMaster;
  expert::Task task = expert::Task::kAnswer;  // kSubPolicy: the sub-policy's task
  std::vector<int> episodes;      // rows: indices into RunEpisodes' specs
  std::vector<int> action_index;  // per row: actions of its trace before this decision
  torch::Tensor features;         // [n, F] image features
  torch::Tensor prev;             // [n] previous subgoal (master) / action (sub-policy,
                                  //   planner) / the repeated action (controller)
  torch::Tensor argument;         // kSubPolicy: [n] argument index
  torch::Tensor hidden;           // [n, H] recurrent state before (controller: the planner's)
  torch::Tensor log_probs;        // [n, choices] log-softmax of the logits
  torch::Tensor value;            // [n] critic (undefined for the controller)
  torch::Tensor entropy;          // [n]
  std::vector<int> choices;       // per row; -1 where no choice was acted on (a cap)
};
using DecisionHook = std::function<void(const DecisionBatch&)>;

// A decision ExecutorConfig::expert is asked to take.
struct ExpertQuery {
  DecisionBatch::Model model = DecisionBatch::Model::kSubPolicy;
  const EpisodeSpec* spec = nullptr;
  int episode = 0;       // index into RunEpisodes' specs
  sim::Pose pose;        // where the agent is
  int repeated = -1;     // kController: the action it would repeat
};

// A batch of running episodes, as agents see it. Episodes are indexed
// 0..size()-1 within the batch; `offset` is the first one's index in the
// caller's list (the hook's episode ids), and episode i's actions are drawn
// from DeriveSeed(config.seed, seed_offset + i), seed_offset being
// `offset` unless given.
class Rollout {
 public:
  Rollout(const std::vector<const EpisodeSpec*>& specs, int offset, const std::string& agent,
          FeatureExtractor* features, const ExecutorConfig& config, const DecisionHook& hook,
          int64_t seed_offset = -1);

  int size() const { return static_cast<int>(eps_.size()); }
  const EpisodeSpec& spec(int i) const { return *eps_[i].spec; }
  // ExecutorConfig::expert's choice for `model` at episode i's pose instead
  // of `choice`, with probability expert_mix; `choice` where it is -1 (no
  // choice) or there is no mixture.
  int MixExpert(int i, DecisionBatch::Model model, int choice, int repeated = -1);
  const task::Trace& trace(int i) const { return eps_[i].tr; }
  const sim::Pose& pose(int i) const { return eps_[i].tr.poses.back(); }
  bool done(int i) const { return eps_[i].done; }
  // True iff episode i runs one subgoal's sub-policy only (spec.subgoal >= 0).
  bool subgoal_episode(int i) const { return eps_[i].spec->subgoal >= 0; }
  int actions(int i) const { return static_cast<int>(eps_[i].tr.actions.size()); }
  Rng& rng(int i) { return eps_[i].rng; }
  const ExecutorConfig& config() const { return cfg_; }
  FeatureExtractor& features() { return *fx_; }

  // Every episode's question text, in episode order.
  std::vector<std::string> QuestionTexts() const;
  // The episodes not yet done nor paused for which `pred(i)` holds (all if
  // null).
  std::vector<int> Active(const std::function<bool(int)>& pred = nullptr) const;

  // Persistent rollouts (PersistentRollout, agent/executor.h). A paused
  // episode is left out of Active(): it waits, as it is, for the next
  // segment.
  void SetPaused(int i, bool paused) { eps_[i].paused = paused; }
  bool paused(int i) const { return eps_[i].paused; }
  // Replaces episode i by a new one of `spec` (kept alive by the caller)
  // with the random stream `seed`; the agent must start it (Agent::Start).
  void Reset(int i, const EpisodeSpec* spec, uint64_t seed);
  // Environment steps taken so far in this rollout: actions, and the
  // agent's own stops and answers.
  int64_t env_steps() const { return env_steps_; }
  // Episode i in flight as JSON (its actions, subgoal spans, random
  // stream), and back: LoadEpisode rebuilds the trace and the task's state
  // by replaying the actions from `spec`'s spawn.
  Json SaveEpisode(int i) const;
  void LoadEpisode(int i, const EpisodeSpec* spec, const Json& saved);

  // Takes movement action `a` in episode i and steps its task (the reward
  // goes into the trace); false once the episode's cap is reached or its
  // task is done (the caller then ends it).
  bool Act(int i, int a);
  // Whether episode i's last action was a forward the walls stopped (the
  // agent did not move).
  bool blocked(int i) const {
    const task::Trace& t = eps_[i].tr;
    return !t.collisions.empty() && t.collisions.back() + 1 == static_cast<int>(t.actions.size());
  }
  // Ends episode i (stopped: by the agent's own stop or answer). An open
  // subgoal span of an EQA episode is closed; a sub-policy episode gets its
  // stop's reward and the task's success.
  void Finish(int i, bool stopped);
  // Ends a random or oracle episode: a sub-policy episode's span is closed
  // first.
  void End(int i, bool stopped = true);

  // The subgoal running in episode i (-1: none). A sub-policy episode opens
  // its spec's subgoal at the start.
  int subgoal(int i) const { return eps_[i].subgoal; }
  // The action index at which the open span started.
  int span_start(int i) const { return eps_[i].span_start; }
  // Opens a span of `subgoal` at the current action.
  void OpenSubgoal(int i, int subgoal);
  // Closes the open span; a sub-policy episode then ends (stopped).
  void CloseSubgoal(int i, bool stopped);

  // Features [n, F] of the current poses of `rows`.
  torch::Tensor Features(const std::vector<int>& rows);
  // Features [n, F] of poses `pose_index` of episode i's expert path.
  torch::Tensor PathFeatures(int i, const std::vector<int>& pose_index);

  // The choice of each of `rows` from its row of `logits` [n, C]: argmax
  // (the first maximum), or a draw from the softmax with the episode's
  // stream where sample(k); -1 where skip(k). One softmax for the whole
  // batch: per-row tensor calls cost more than the policy's step.
  std::vector<int> Choose(const std::vector<int>& rows, const torch::Tensor& logits,
                          const std::function<bool(int)>& sample,
                          const std::function<bool(int)>& skip = nullptr);

  // Sends one batched decision to the hook (if any). `logits` [n, C];
  // `value` [n] or undefined.
  void Emit(DecisionBatch::Model model, expert::Task task, const std::vector<int>& rows,
            const torch::Tensor& features, const std::vector<int64_t>& prev,
            const torch::Tensor& argument, const torch::Tensor& hidden_before,
            const torch::Tensor& logits, const torch::Tensor& value,
            const std::vector<int>& choices);

  // The traces, moved out (the batch is finished).
  std::vector<task::Trace> TakeTraces();
  // Episode i's trace, moved out (the episode is done).
  task::Trace TakeTrace(int i);

 private:
  struct Episode {
    const EpisodeSpec* spec = nullptr;
    task::Trace tr;
    bool done = false;
    bool paused = false;
    int cap = 0;  // action cap of this episode
    Rng rng{1};
    int subgoal = -1;  // the open span's subgoal
    int span_start = 0;
    task::SubgoalEpisode sub_task;  // sub-policy episodes
    task::EqaEpisode eqa_task;      // EQA episodes
  };
  std::vector<Episode> eps_;
  int offset_;  // index of eps_[0] in RunEpisodes' specs
  int64_t env_steps_ = 0;
  FeatureExtractor* fx_;
  const ExecutorConfig& cfg_;
  const DecisionHook& hook_;
  std::string agent_;
};

// An agent: decides for every episode of a batch. One instance runs one
// batch (RunEpisodes makes a new one per batch).
class Agent {
 public:
  virtual ~Agent() = default;
  // Sets up the agent's state for every episode of `r` (the episodes are at
  // their spawns, their tasks reset): recurrent states, warm starts along
  // the expert path before the spawn (config().warm_start).
  virtual void Init(Rollout& r) = 0;
  // Persistent rollouts (agent/executor.h, PersistentRollout), for agents
  // that are trained by n-step RL; the others need not implement them.
  // Start: episodes `rows` of an initialised rollout were Reset to new
  // spawns; set them up as Init does.
  virtual void Start(Rollout& r, const std::vector<int>& rows);
  // The agent's state of episode i in flight as JSON, and back (after
  // Rollout::LoadEpisode; the rollout was initialised with Init).
  virtual Json SaveEpisode(const Rollout& r, int i) const;
  virtual void LoadEpisode(Rollout& r, int i, const Json& saved);
  // One tick: every episode of `active` (not done, in index order) takes at
  // most one action or ends; a tick that neither acts nor ends an episode
  // must change the agent's state so that the episode does one or the
  // other within a bounded number of ticks.
  virtual void Tick(Rollout& r, const std::vector<int>& active) = 0;
};

// A tensor of int64 values.
torch::Tensor Longs(const std::vector<int64_t>& v);

// One batched step of a recurrent policy for episodes `rows`: their
// current features [n, F] and their rows of `hidden` (the state before,
// [n, H]) go to `step(features, before)`, which returns the policy's
// output; `hidden`'s rows are updated to its new state.
struct RecurrentStep {
  nn::RecurrentOutput out;
  torch::Tensor features, before;
};
template <typename Step>
RecurrentStep StepRecurrent(Rollout& r, const std::vector<int>& rows, torch::Tensor* hidden,
                            Step step) {
  const torch::Tensor idx = Longs(std::vector<int64_t>(rows.begin(), rows.end()));
  RecurrentStep s;
  s.features = r.Features(rows);
  s.before = hidden->index_select(0, idx);
  s.out = step(s.features, s.before);
  hidden->index_copy_(0, idx, s.out.hidden[0]);
  return s;
}

}  // namespace nmc::agent

#endif  // NMC_AGENT_AGENT_H_
