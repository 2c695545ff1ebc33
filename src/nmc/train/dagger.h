// DAgger (Ross, Gordon and Bagnell 2011) for NMC's sub-policies with our
// expert, beyond the paper (docs/training.md, "DAgger"): behaviour cloning
// sees only the states on the expert's own paths, so a cloned policy that
// drifts off them meets states it was never taught. DAgger rolls out the
// current policy (the expert's action taken instead with probability beta,
// decaying over iterations), labels every state it visited with the
// expert's action from there (on the subgoal's own target, the field the
// shaped reward measures: stop where stopping succeeds),
// aggregates these with the expert paths and every earlier iteration's
// states, and retrains on all of it.
#ifndef NMC_TRAIN_DAGGER_H_
#define NMC_TRAIN_DAGGER_H_

#include <string>
#include <vector>

#include "nmc/agent/decompose.h"
#include "nmc/agent/episodes.h"
#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/eqa/dataset.h"
#include "nmc/nn/cnn.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/trace.h"
#include "nmc/train/bc.h"

namespace nmc::train {

struct DaggerConfig {
  BcConfig bc;                   // the retraining: batch, lr, optimizer, threads, seed
  int iterations = 4;            // rollout + relabel + retrain rounds after BC
  int epochs_per_iteration = 3;  // passes over the aggregate after each round's rollouts
  double beta = 0.5;             // round 1's expert mix (round 0, BC itself, is all expert)
  double beta_decay = 0.5;       // round i mixes beta * beta_decay^(i - 1)
  bool sample = true;            // sample the policy's actions in the rollouts (else argmax)
  // Roll out from random poses in the room each subgoal is called in too
  // (as `eval subpolicies` does), not only from the expert's step.
  bool suitable_room_spawns = true;
  // Rollouts a round: a random draw of this many of those episodes (0:
  // all). Each rolled-out state is kept (features included) for the rest
  // of the run: the paper preset's 7,000 train questions need a cap.
  int episodes_per_round = 0;
  // Label the expert paths' states with the relabelling expert too, so
  // that the whole aggregate has one teacher: the planner's A* actions and
  // task::IdealAction's greedy descent agree on only about 60% of the
  // expert paths' states (small preset; round 0's `agreement`), the rest
  // being other, about as short ways.
  bool relabel_expert_paths = false;
  // The relabelling expert: "greedy" (task::IdealAction: the steepest
  // heading, and a stop where no forward move descends the field, success
  // or not) or "lookahead" (task::LookaheadAction: turns only where that
  // saves a forward move, never stops outside success). Greedy is the
  // default: on the small preset's validation after round 1, 20.3% mean
  // success against lookahead's 14.5% (results/small/beyond/).
  std::string teacher = "greedy";
};
// The teacher's action at `pose` (DaggerConfig::teacher).
int TeacherAction(const DaggerConfig& c, const task::SubgoalTarget& target, const sim::Pose& pose);
const FieldTable<DaggerConfig>& DaggerConfigFields();
Json DaggerConfigToJson(const DaggerConfig& c);
DaggerConfig DaggerConfigFromJson(const JsonReader& r);

// The settings of a DaggerConfig's JSON that a resumed run must share:
// all but the threads, BC's epochs and checkpoint interval (not DAgger's)
// and the policy sizes (the init checkpoint's).
Json DaggerResumeKey(Json config);

// The expert mix of round `iteration` (1-based; 0 is BC: 1).
double DaggerBeta(const DaggerConfig& c, int iteration);

// One visited sub-policy episode, relabelled: the poses the agent was at
// (spawn first), the action it took before each (kStartAction first) and
// the expert's action from each.
struct LabelledPath {
  int question = -1;  // index into the dataset's questions
  expert::Task task = expert::Task::kExitRoom;
  int argument = 0;
  std::vector<sim::Pose> poses;
  std::vector<int> prev, labels;
  Json ToJson() const;
  static LabelledPath FromJson(const JsonReader& r);
};
// Relabels a sub-policy episode's trace (Trace::subgoal set) with the
// expert on `target` (`config`'s teacher): a decision at every pose it
// visited, the last included (where it stopped, or where its cap ended it).
LabelledPath LabelSubgoalTrace(const DaggerConfig& config, const task::SubgoalTarget& target,
                               const task::Trace& trace, int question);

// The aggregate: `base` (the expert paths' features) with every labelled
// path appended as a record of its own (its question's tokens), and the
// decision sequences over all of them. `features` [rows, F] are the
// labelled paths' poses in order.
void AppendLabelledPaths(const std::vector<LabelledPath>& paths, const torch::Tensor& features,
                         const eqa::Dataset& data, PathFeatures* pf,
                         std::vector<agent::DecisionSequence>* seqs);

struct DaggerRound {
  int iteration = 0;
  double beta = 1;
  int episodes = 0;
  int64_t env_steps = 0;        // actions and stops of this round's rollouts
  int64_t decisions = 0;        // states labelled this round
  // Fraction of the actions taken that the expert would take; round 0: of
  // the expert paths' actions that task::IdealAction also takes.
  double agreement = 0;
  int64_t aggregate = 0;        // decisions trained on after this round (expert paths included)
  BcScores train;               // the last retraining epoch
  Json val;                     // success per task and spawn mode on val (greedy)
  double seconds = 0;
  Json ToJson() const;
  static DaggerRound FromJson(const JsonReader& r);  // ToJson's fields back
};
struct DaggerReport {
  std::vector<DaggerRound> rounds;  // round 0: the BC policy's validation
  int kept = 0;                     // the round kept in the checkpoint (best on val)
  int64_t env_steps = 0;            // all rollouts' (the RL budget they count against)
  double seconds = 0;               // this process's time
  bool trained = false;             // false: the run was already finished
  Json config;
  Json ToJson() const;
};

// DAgger on the sub-policies of `init` (a subpolicies checkpoint, from
// BC). Writes `out` (kind subpolicies: every executor loads it) with the
// round whose mean validation success over tasks and spawn modes is best,
// and `<out>.last` after every round: weights, optimizer, every labelled
// path so far, the rounds' reports. Resumes from `<out>.last` when
// `resume`; the run records its inputs (dataset, `cnn_path`, `init` by
// checksum) and settings and refuses a resume under others.
DaggerReport TrainDagger(const eqa::Dataset& data, nn::MultitaskCnn cnn, const DaggerConfig& config,
                         const std::string& init, const std::string& out, bool resume,
                         bool progress, const std::string& cnn_path = "");

}  // namespace nmc::train

#endif  // NMC_TRAIN_DAGGER_H_
