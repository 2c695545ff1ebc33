// Reinforcement fine-tuning (paper sec. 3.3; docs/training.md):
//
// * sub-policies and the NMC master by advantage actor-critic with GAE.
//   What is built is the synchronous, batched form of A3C's estimator: a
//   batch of complete episodes is rolled out with the current policy (one
//   batched model call per tick across environments), then one update is
//   made from it. There are no asynchronous workers and no stale
//   gradients; on two CPU cores this is several times faster than
//   single-environment threads. It is named "A2C" in logs for what it is.
// * PACMAN by REINFORCE as EQA's reference code trains it, with episodes
//   batched per update (EQA: one episode per update).
//
// Rollouts go through the same executor (agent/executor.h) and task layer
// (task/) that evaluation uses, so success and reward mean one thing
// everywhere. Every run resumes from `<out>.last` after a kill: weights,
// optimizer, curriculum, baseline, counters; random streams are derived
// from (seed, update index), so a resumed run equals an uninterrupted one
// in single-thread mode.
#ifndef NMC_TRAIN_RL_H_
#define NMC_TRAIN_RL_H_

#include <string>
#include <vector>

#include "nmc/agent/agent.h"
#include "nmc/agent/models.h"
#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/dist/group.h"
#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/nn/policy.h"
#include "nmc/task/curriculum.h"
#include "nmc/task/subgoal_task.h"

namespace nmc::train {

// The model an RL run trains: one enum names the three models everywhere
// (agent::PolicyKindNames: "master", "subpolicies", "pacman").
using RlModel = agent::PolicyKind;
// How an update's experience is gathered (docs/training.md, "Rollouts").
enum class RlRollout : int {
  kEpisodes = 0,  // a batch of complete episodes per update
  kNStep,         // n-step segments over persistent environments (PACMAN: episodes)
  kRefill,        // complete episodes, an ended slot refilled at once (PACMAN: episodes)
};
const EnumNames<RlRollout>& RlRolloutNames();  // "episodes", "n-step", "refill"

struct RlConfig {
  expert::Task task = expert::Task::kFindObject;  // sub-policies: the task trained
  int64_t env_steps = 60000;    // training budget in environment steps (actions, stops included)
  int episodes_per_update = 64; // episodes per update; n-step: environments stepped together
  RlRollout rollout = RlRollout::kEpisodes;
  int rollout_decisions = 16;        // n-step: sub-policy decisions per environment and update
  int master_rollout_decisions = 2;  // n-step: master decisions per environment and update
  // How the master's and PACMAN's states are warmed before the spawn
  // (agent::WarmStart); evaluation uses the same.
  agent::WarmStart warm_start = agent::WarmStart::kPreviousStep;
  double gamma = 0.99;          // discount (the usual value)
  double lambda = 0.95;         // GAE lambda
  double lr = 3e-4;             // Adam; under BC's 1e-3 (1e-4 learnt slower on small)
  double entropy = 0.01;        // entropy bonus weight
  double value_coef = 0.5;      // value-loss weight
  double grad_clip = 1.0;       // global gradient-norm clip; 0: none
  bool normalize_advantages = true;  // per update batch
  int value_warmup_updates = 5;      // critic-only updates first when starting from BC
  task::RewardConfig rewards;   // sub-policy rewards; master/PACMAN take theirs below
  double master_progress_per_step = 0.02;  // master's shaped reward per step of progress
  bool master_ideal_subpolicies = false;   // master on ideal sub-policies (no --subpolicies)
  task::CurriculumConfig curriculum;
  // PACMAN (EQA's REINFORCE).
  double pacman_progress_per_step = 0.005;  // EQA: 0.005 per step of connMap progress
  double pacman_lr = 1e-5;       // EQA: SGD 1e-5 per episode; ours: Adam (batched)
  double pacman_baseline_decay = 0.95;  // moving average of episode reward (EQA 0.95 / 0.05)
  double pacman_m0 = 0.1;        // EQA's curriculum: spawn max(3, floor(m L)) back, m from 0.1
  double pacman_m_step = 0.1;    //   +0.1 when the average reward exceeds 0.35,
  double pacman_m_threshold = 0.35;
  int pacman_m_check_episodes = 51;  //   checked every ~51 episodes
  // Evaluation on validation houses during training (Fig. 3).
  int64_t eval_every = 25000;   // env steps between evaluations (0: only at the end)
  int eval_max_episodes = 200;  // per evaluation (first ones of the val split)
  int threads = 2;              // LibTorch and rendering threads
  int checkpoint_every = 5;     // updates
  uint64_t seed = 1;
};
const FieldTable<RlConfig>& RlConfigFields();
Json RlConfigToJson(const RlConfig& c);
// Missing fields keep their defaults; unknown or out-of-range ones throw
// InputError naming the field.
RlConfig RlConfigFromJson(const JsonReader& r);

// Where a run starts and what it leans on.
struct RlInputs {
  std::string init;         // checkpoint to start from ("" = from scratch; master/PACMAN need it)
  std::string subpolicies;  // master: the (fine-tuned) sub-policies to run under it
  std::string vqa;          // master / PACMAN: the frozen VQA model
  std::string cnn;          // the CNN's checkpoint (recorded; the CNN itself is passed in)
};

struct RlReport {
  int64_t env_steps = 0;
  int updates = 0;
  double seconds = 0;        // this process's training time
  double steps_per_s = 0;    // env steps per second, learning included
  bool trained = false;      // this process took env steps (false: the run was finished)
  Json history;              // per update and per evaluation
  int world_size = 0;        // in a group only: its ranks
  int effective_batch = 0;   // in a group only: environments per update over all ranks
  Json ToJson() const;
};

// In a group (docs/distributed.md) each rank runs its own environments
// from its own random streams (dist::RankSeed), every update is
// synchronous over the ranks (gradients all-reduced, the curriculum fed
// every rank's episodes in rank order), validation is sharded, and rank 0
// alone writes; every rank resumes from the same checkpoint.
// Trains `model` with `config`, writing `out` (the final model, kind as
// BC's so that every executor loads it) and `<out>.last` (resumable state)
// every checkpoint_every updates; `<out>.history.json` holds the curves.
// Resumes when `<out>.last` exists and `resume`. The run records its
// inputs (each file's checksum, the dataset's) and settings; a resume whose
// inputs or settings differ (other than env_steps, threads and
// checkpoint_every) is refused naming the difference, and a re-run of a
// finished run writes nothing.
RlReport TrainRl(const eqa::Dataset& data, nn::MultitaskCnn cnn, RlModel model,
                 const RlConfig& config, const RlInputs& inputs, const std::string& out,
                 bool resume, bool progress, dist::Group* group = nullptr);

// PACMAN's REINFORCE returns for one episode as EQA's code computes them:
// `action_rewards` (one per action: 0.005 x connMap progress in steps, 0
// for turns and collisions) followed by the terminal reward at the stop,
// `success` only if the agent stopped and answered correctly; R_t = r_t +
// gamma R_{t+1}. Returns one return per action plus one for the stop
// (A + 1 values) and the episode's total reward in *total.
std::vector<double> PacmanReturns(const std::vector<double>& action_rewards, bool stopped,
                                  bool correct, double success, double gamma, double* total);

// Records an update's episode successes (this rank's, `mine`) in the
// curriculum's window; in a group every rank's, in rank order, so that
// every rank's curriculum (and alpha) stays the same. Returns how many
// episodes there were over the group and how many succeeded.
std::pair<int64_t, int64_t> RecordEpisodeSuccesses(const std::vector<bool>& mine, int64_t env_steps,
                                                   dist::Group* group, task::Curriculum* curriculum);

// One measured stretch of sub-policy A2C on config.task (learning
// included) for `bench rl`, from `init` ("" = scratch): env steps per
// second over `updates` updates after two warm-up updates; in a group,
// every rank's steps (each rank its own environments, the updates
// synchronous).
double BenchSubpolicyRl(const eqa::Dataset& data, nn::MultitaskCnn cnn, const RlConfig& config,
                        const std::string& init, int updates, dist::Group* group = nullptr,
                        double* seconds_per_update = nullptr);

}  // namespace nmc::train

#endif  // NMC_TRAIN_RL_H_
