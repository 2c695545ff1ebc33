// Executors: run batches of episodes of NMC (master + sub-policies),
// PACMAN (planner + controller), a random agent or the oracle (the expert
// path), then answer with the frozen VQA model. Episodes of a batch are
// stepped together so that every model call and every feature render is one
// batched call across environments.
#ifndef NMC_EVAL_EXECUTOR_H_
#define NMC_EVAL_EXECUTOR_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/eval/trace.h"
#include "nmc/task/eqa_task.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/train/bc.h"
#include "nmc/train/features.h"
#include "nmc/train/vqa_train.h"

namespace nmc::eval {

enum class AgentKind : int { kNmc = 0, kPacman, kRandom, kOracle };
const char* AgentName(AgentKind a);  // "nmc", "pacman", "random", "oracle"
// Throws InputError naming `field` for an unknown name.
AgentKind ParseAgent(const std::string& name, const std::string& field);

struct EpisodeSpec {
  const eqa::QuestionRecord* record = nullptr;
  const env::HouseWorld* world = nullptr;
  int spawn_index = 0;  // pose index on the expert path to start from
  int k = 0;            // T-k label for reports (0: none)
  // >= 0: a sub-policy episode: run only this subgoal's sub-policy (NMC),
  // ending when it stops or after subgoal_max_actions; no answering. It is
  // stepped through a task::SubgoalEpisode on `target` (required then).
  int subgoal = -1;
  int plan_step = -1;  // sub-policy episodes: the plan step (oracle: its end)
  std::shared_ptr<const task::SubgoalTarget> target;
  // Sub-policy episodes: start here instead of at path.poses[spawn_index]
  // (random spawns in a suitable room).
  bool use_spawn_pose = false;
  sim::Pose spawn_pose;
  // EQA episodes: the target distance (built per question if null).
  std::shared_ptr<const task::TargetDistance> distance;
};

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
};
const char* WarmStartName(WarmStart w);  // "none", "symmetric", "subgoal-hint"

struct ExecutorConfig {
  int max_actions = 100;         // per episode (EQA: 100)
  int subgoal_max_actions = 50;  // a sub-policy's cap before the master decides again
  int max_master_steps = 30;     // master decisions per episode
  WarmStart warm_start = WarmStart::kSymmetric;  // see WarmStart
  // Sample the top-level policy (NMC's master, a sub-policy in sub-policy
  // episodes, PACMAN's planner and controller) instead of argmax.
  bool sample = false;
  bool sample_subpolicies = false;  // sample the sub-policies under NMC's master too
  // NMC's master runs on ideal sub-policies (task::IdealAction on the
  // subgoal's target from the room it is called in) instead of the learnt
  // ones: the paper's "perfect sub-policies", for tests and ablations.
  bool ideal_subpolicies = false;
  int batch = 64;                // episodes stepped together
  int top_answers = 5;           // answers (with probabilities) kept in a trace
  task::RewardConfig rewards;    // the task layer's rewards recorded in traces
  uint64_t seed = 1;             // random agent and sampling
};
Json ExecutorConfigToJson(const ExecutorConfig& c);
ExecutorConfig ExecutorConfigFromJson(const JsonReader& r);

// What the agents need: the policies for NMC / PACMAN and the VQA model
// (may be null for sub-policy episodes).
struct Agents {
  train::PolicyBundle* policies = nullptr;
  train::VqaBundle* vqa = nullptr;
};

// One batched model decision, as the executor took it: what training
// needs to recompute it with gradients (inputs, the state before it) and
// what the policy said (log-probabilities, values, entropies).
struct DecisionBatch {
  enum class Model : int { kMaster = 0, kSubPolicy, kPlanner, kController };
  Model model = Model::kMaster;
  int task = -1;                  // kSubPolicy: 0 exit-room, 1 find-room, 2 find-object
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

// Runs every episode of `specs` with `agent` and returns their traces in
// the same order. Deterministic given the config's seed. `hook`, if set,
// sees every model decision.
std::vector<Trace> RunEpisodes(AgentKind agent, const std::vector<EpisodeSpec>& specs,
                               const Agents& agents, train::FeatureExtractor* features,
                               const ExecutorConfig& config, bool progress = false,
                               const DecisionHook& hook = nullptr);

// Fills trace->answer, top_answers and truth_rank from the VQA model over
// the last `vqa.model->config().frames` poses of (expert path before the
// spawn) + trace poses.
void AnswerEpisodes(const std::vector<EpisodeSpec>& specs, train::VqaBundle& vqa,
                    train::FeatureExtractor* features, int top_answers,
                    std::vector<Trace>* traces);

}  // namespace nmc::eval

#endif  // NMC_EVAL_EXECUTOR_H_
