// The RL trainer's pieces, shared by its files (not part of the library's
// interface; train/rl.h is):
//   rl_trainer.cc    model setup, one update's rollout, evaluation, checkpointed rollouts
//   rl_spawns.cc     the training and validation spawns (curriculum, pools)
//   rl_a2c.cc        sub-policy and master actor-critic: rewards, GAE, n-step segments
//   rl_reinforce.cc  PACMAN's REINFORCE
//   rl_steps.cc      recorded decisions, padding, the run state
//   rl.cc            settings, the run loop (resume, checkpoints), benchmarks
#ifndef NMC_TRAIN_RL_TRAINER_H_
#define NMC_TRAIN_RL_TRAINER_H_

#include <torch/torch.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nmc/agent/episodes.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/core/json_util.h"
#include "nmc/core/stopwatch.h"
#include "nmc/core/rng.h"
#include "nmc/dist/group.h"
#include "nmc/env/worlds.h"
#include "nmc/task/curriculum.h"
#include "nmc/task/trace.h"
#include "nmc/train/rl.h"

namespace nmc::train::rl_internal {

// Random streams of one update, derived so that a resumed run draws the
// same numbers as an uninterrupted one.
constexpr uint64_t kSpawnStream = 0x5A000000ull;
constexpr uint64_t kActionStream = 0xAC000000ull;
constexpr uint64_t kTorchStream = 0x70000000ull;
// n-step rollouts: episode s's spawn (its actions: ExecutorConfig::seed).
constexpr uint64_t kNStepSpawnStream = 0x5B00000000ull;
// Episodes per padded learning pass (LengthBuckets).
constexpr int kLearnBucket = 16;

// One episode's decisions by the model being trained, as the executor's
// hook saw them (rows with a choice only).
struct EpisodeSteps {
  std::vector<torch::Tensor> feats;  // [F] each
  std::vector<int64_t> prev, choice, action_index;
  std::vector<double> value;
  torch::Tensor h0;      // [H]: the recurrent state before the first decision
  torch::Tensor h_last;  // [H]: the state before the last decision (n-step bootstrap)
  int64_t argument = 0;
  const eqa::QuestionRecord* record = nullptr;
  // n-step: the environment and episode this piece of an episode belongs to.
  int slot = -1;
  int64_t serial = -1;
  // PACMAN's controller decisions.
  std::vector<torch::Tensor> c_feats, c_state;
  std::vector<int64_t> c_action, c_choice, c_index, c_parent;
  int size() const { return static_cast<int>(choice.size()); }
};

// Records the decisions of `model` (and, for PACMAN, the controller's).
agent::DecisionHook Recorder(agent::DecisionBatch::Model model, expert::Task task,
                             std::function<EpisodeSteps&(int episode)> steps_of);

// Episodes' per-decision sequences as padded [B, T] tensors.
struct Padded {
  std::vector<int> rows;  // episode index of each batch row
  int64_t T = 0;
  torch::Tensor feats, prev, choice, mask, h0;  // [B,T,F], [B,T], [B,T], [B,T] float, [1,B,H]
  torch::Tensor argument;                       // [B]
};

// `only`: the episodes to take (all if empty); episodes without decisions
// are left out.
Padded Pad(const std::vector<EpisodeSteps>& eps, const std::vector<int>& only = {});
// [B, T] tensor of per-decision numbers of the padded rows.
torch::Tensor PadValues(const Padded& p, const std::vector<std::vector<double>>& per_episode);

// Everything one RL run keeps between updates (and across a resume).
struct RunState {
  int updates = 0;
  int64_t env_steps = 0;
  int64_t next_eval = 0;
  Json history = Json::array();      // per update
  Json evaluations = Json::array();  // per evaluation on val
  task::Curriculum curriculum;
  // PACMAN.
  double baseline = 0;
  double pacman_m = 0.1;
  double m_window_reward = 0;
  int m_window_episodes = 0;
  Json rollout;  // n-step: the environments in flight (PersistentRollout::Save); refill: {"next_serial"}
  Json ToJson() const;
  void Load(const Json& j, const std::string& source);
};

// The model being trained and what it runs with.
class Trainer {
 public:
  Trainer(const eqa::Dataset& data, nn::MultitaskCnn cnn, RlModel model, const RlConfig& cfg,
          const RlInputs& in, dist::Group* group);

  dist::Group* group() const { return group_; }
  bool main() const { return !group_ || group_->main(); }
  // A count over the group (this rank's alone without one).
  int64_t Total(int64_t x) const {
    return group_ ? static_cast<int64_t>(group_->Sum(static_cast<double>(x))) : x;
  }

  RunState& state() { return state_; }
  torch::nn::Module& module() { return *module_; }
  torch::optim::Optimizer& optimizer() { return *opt_; }
  int64_t Budget() const { return cfg_.env_steps; }

  // One rollout of a batch of episodes and one update from it; returns the
  // env steps it took.
  int64_t Update();

  // Counts an update's env steps and appends its history entry.
  int64_t EndUpdate(Json h, int64_t taken, Json seconds);

  // Render and CNN seconds of the feature pipeline since `f0`.
  double FeatureSeconds(const agent::FeatureStats& f0) const {
    const agent::FeatureStats f = fx_.stats();
    return f.render_s + f.cnn_s - f0.render_s - f0.cnn_s;
  }

  // Success (sub-policies) or accuracy (master, PACMAN) on validation with
  // greedy actions; appended to the evaluations.
  Json Evaluate();

  // Episodes on validation: in a group over the ranks, traces on rank 0.
  std::vector<task::Trace> Run(const std::vector<agent::EpisodeSpec>& specs, const agent::ExecutorConfig& ec,
                               bool answer);

  std::pair<int64_t, int64_t> RecordSuccesses(const std::vector<bool>& mine) {
    return RecordEpisodeSuccesses(mine, state_.env_steps, group_, &state_.curriculum);
  }

  Json CheckpointConfig() const;

  // Before a checkpoint: the environments in flight go into the run state.
  // In a group every rank calls it (rank 0 gets each rank's environments,
  // as {"ranks": [...]}, in rank order).
  void SaveRollout();

 private:
  // The agent being trained, sharing the trained modules.
  agent::LoadedAgent Agent() const {
    return {model_ == RlModel::kPacman ? "pacman" : "nmc", bundle_};
  }
  agent::VqaBundle* Vqa() {
    return model_ == RlModel::kSubPolicies ? nullptr : &vqa_;
  }

  agent::ExecutorConfig Executor(bool sample) const;

  void BuildPools();

  std::shared_ptr<const task::TargetDistance> DistanceOf(const eqa::QuestionRecord* r);

  // The batch's spawns under the curriculum.
  std::vector<agent::EpisodeSpec> TrainSpecs(Rng* rng);

  // One training spawn under the curriculum: a plan step of the task
  // (sub-policies) or a question (master, PACMAN).
  agent::EpisodeSpec DrawSpec(Rng* rng);

  agent::EpisodeSpec SubgoalSpec(const eqa::QuestionRecord* r, int k, int spawn_index);
  agent::EpisodeSpec EqaSpec(const eqa::QuestionRecord* r, int spawn_index);

  // A training spec in a checkpoint: its question's index in the dataset,
  // plan step (sub-policies) and spawn.
  Json SpecToJson(const agent::EpisodeSpec& s) const {
    return {{"question", s.record - data_.questions.data()}, {"plan_step", s.plan_step},
            {"spawn_index", s.spawn_index}};
  }
  agent::EpisodeSpec SpecFromJson(const Json& j);

  agent::DecisionBatch::Model Kind() const;
  bool NStep() const { return cfg_.rollout == RlRollout::kNStep && model_ != RlModel::kPacman; }
  bool Refill() const { return cfg_.rollout == RlRollout::kRefill && model_ != RlModel::kPacman; }
  bool Success(const task::Trace& t) const {
    return model_ == RlModel::kSubPolicies ? t.success : t.truth_rank == 1;
  }

  // The rewards of decisions `e` (one episode's, or in n-step rollouts a
  // piece of one) from the episode's trace: a sub-policy's, one per action
  // and for its stop; the master's, the shaped rewards of the actions its
  // subgoal took (the connMap progress over the master step), plus the
  // answer's on the episode's last decision when it `ended`.
  std::vector<double> DecisionRewards(const EpisodeSteps& e, const task::Trace& t, bool ended) const;

  // Sub-policy or master, complete episodes: GAE over each episode's
  // decisions and one actor-critic step.
  Json ActorCriticUpdate(const std::vector<agent::EpisodeSpec>& specs,
                         const std::vector<task::Trace>& traces,
                         std::vector<EpisodeSteps>& steps);

  // One actor-critic step from decisions `steps` (episodes or pieces of
  // them, each from its own h0) with their advantages (normalised here if
  // asked) and returns; critic only during the warm-up.
  Json Learn(const std::vector<EpisodeSteps>& steps, std::vector<std::vector<double>>* adv,
             const std::vector<std::vector<double>>& ret);

  torch::Tensor MasterQuestions(const std::vector<std::string>& texts);

  // ---- n-step rollouts over persistent environments ----

  agent::PersistentRollout& Persistent();

  // The piece of slot's current episode that this segment records.
  EpisodeSteps& PieceOf(int slot);

  // The critic at the cut of pieces `cut` (episodes that go on): one
  // no-grad pass over each piece's last decision and the state it waits at.
  std::vector<double> CutValues(const std::vector<int>& cut);

  // One segment of n decisions per environment and one update from it.
  int64_t UpdateNStep();

  // Refill rollouts: the persistent environments run until
  // episodes_per_update episodes have ended (with any that end on the same
  // tick), and the update learns from those whole episodes (the others go on into the next update, their
  // decisions kept in open_). Before a checkpoint, and when the budget is
  // near, no slot is refilled and the update runs until every slot has
  // emptied, so that a checkpoint holds no episode in flight.
  int64_t UpdateRefill();
  // Whether this update drains the environments.
  bool Draining() const;
  // Slot's episode in open_ (its decisions so far), made at its first one.
  EpisodeSteps& OpenOf(int slot);

  // This rank's saved environments; a checkpoint of another group size is
  // refused (its environments are not this group's).
  Json RankRollout() const;

  // PACMAN by REINFORCE as EQA's code: returns with gamma over the actions,
  // advantage against a moving average of episode reward, planner and
  // controller losses each averaged over their own decisions.
  Json PacmanUpdate(const std::vector<agent::EpisodeSpec>& specs,
                    const std::vector<task::Trace>& traces, std::vector<EpisodeSteps>& steps);

  const eqa::Dataset& data_;
  RlModel model_;
  RlConfig cfg_;
  env::Worlds worlds_;
  agent::FeatureExtractor fx_;
  agent::PolicyBundle bundle_;
  agent::VqaBundle vqa_;
  std::shared_ptr<torch::nn::Module> module_, trained_;
  std::unique_ptr<torch::optim::Adam> opt_, value_opt_;
  std::vector<torch::Tensor> value_params_;
  int warmup_ = 0;
  dist::Group* group_ = nullptr;
  uint64_t seed_ = 0;  // this rank's training streams (the run's seed on rank 0; eval keeps cfg_.seed)
  task::TargetCache targets_;
  std::map<const eqa::QuestionRecord*, std::shared_ptr<const task::TargetDistance>> distances_;
  std::vector<const eqa::QuestionRecord*> train_questions_;
  std::vector<std::pair<const eqa::QuestionRecord*, int>> train_steps_;
  std::vector<agent::EpisodeSpec> val_suitable_, val_expert_, val_eqa_;
  RunState state_;
  // n-step rollouts: the environments, and this segment's decisions.
  std::unique_ptr<agent::PersistentRollout> persistent_;
  std::vector<EpisodeSteps> pieces_;
  std::map<int, int> current_;  // slot -> its piece in pieces_
  // Refill rollouts: the decisions of the episodes in flight, by serial.
  std::map<int64_t, EpisodeSteps> open_;
};

}  // namespace nmc::train::rl_internal

#endif  // NMC_TRAIN_RL_TRAINER_H_
