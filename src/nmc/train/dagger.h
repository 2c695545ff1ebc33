// DAgger (Ross, Gordon and Bagnell 2011) with our expert, beyond the paper
// (docs/training.md, "DAgger"), for every model: NMC's sub-policies, NMC's
// master and PACMAN. Behaviour cloning sees only the states on the
// expert's own paths, so a cloned policy that drifts off them meets states
// it was never taught. DAgger rolls out the current policy (the expert's
// choice taken instead with probability beta, decaying over iterations),
// labels every decision it made with the expert's choice from there,
// aggregates these with the expert paths and every earlier iteration's
// decisions, and retrains on all of it.
//  - sub-policies: the expert action toward the subgoal's own target (the
//    field the shaped reward measures), stop where stopping succeeds;
//  - master: the first subgoal of the lifted planner path from the agent's
//    pose to the question's goal (task::MasterExpertSubgoal), its history
//    its own;
//  - PACMAN: the planner's action toward the question's goal, and the
//    controller's continue where that action is the one it would repeat.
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
#include "nmc/agent/agent.h"
#include "nmc/expert/planner.h"
#include "nmc/task/subgoal_task.h"
#include "nmc/task/teacher.h"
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
  // The sub-policies' relabelling expert: "greedy" (task::IdealAction: the
  // steepest heading, and a stop where no forward move descends the field,
  // success or not), "lookahead" (task::LookaheadAction: turns only where
  // that saves a forward move, never stops outside success) or "planner"
  // (A* from the state into the success region, task::PlanToSubgoal; the
  // master and PACMAN always use the planner). The planner is the default:
  // on the small preset's validation, mean success after round 1 23.4%
  // against greedy's 20.3% and lookahead's 14.5%, after round 3 33.6%
  // against greedy's 20.6% (results/small/beyond/).
  std::string teacher = "planner";
  // The master's label at a decision right after a find-object call for the
  // question's object that stopped in the target's room: answer, whatever
  // the call's success, as on BC's lifted plans (where find-object always
  // ends in answer). Off, the planner's label from the stop is taken:
  // find-object again wherever the stop missed the object, which made the
  // master answer less each round (results/paper/beyond/).
  bool answer_after_find_object = false;
};
const FieldTable<DaggerConfig>& DaggerConfigFields();
Json DaggerConfigToJson(const DaggerConfig& c);
DaggerConfig DaggerConfigFromJson(const JsonReader& r);

// The settings of a DaggerConfig's JSON that a resumed run must share:
// all but the threads, BC's epochs and checkpoint interval (not DAgger's)
// and the policy sizes (the init checkpoint's).
// The key also names the model DAgger trains.
Json DaggerResumeKey(Json config, BcModel model);
// What a DAgger run records of its inputs (train/run_record.h): the
// dataset, and `cnn_path`, `init` and, for the master, `subpolicies` by
// checksum.
Json DaggerInputs(const std::string& dataset_checksum, const std::string& cnn_path,
                  const std::string& init, BcModel model, const std::string& subpolicies);

// The expert mix of round `iteration` (1-based; 0 is BC: 1).
double DaggerBeta(const DaggerConfig& c, int iteration);

// One visited episode, relabelled: the poses the agent decided at (spawn
// first) and, per decision, the choice before it (the agent's own: the
// previous action, subgoal or planner action; kStartAction / kStartSubgoal
// first) and the expert's choice from there.
//  - sub-policies: a decision at every pose (`at` empty);
//  - master and PACMAN: decision i at poses[at[i]], after the expert path's
//    decisions before the spawn (spawn_index on the record's path: the
//    warm start's context, DaggerContext); PACMAN's controller decisions
//    in ctrl_*: at poses[ctrl_at[j]], repeating ctrl_action[j] chosen by
//    planner decision ctrl_parent[j] (counting the context's), label
//    kControllerContinue or kControllerStop.
struct LabelledPath {
  int question = -1;  // index into the dataset's questions
  expert::Task task = expert::Task::kExitRoom;  // sub-policies; else kAnswer
  int argument = 0;
  int spawn_index = 0;
  std::vector<sim::Pose> poses;
  std::vector<int> prev, labels, at;
  std::vector<int> ctrl_at, ctrl_action, ctrl_parent, ctrl_labels;
  int decisions() const { return static_cast<int>(labels.size() + ctrl_labels.size()); }
  Json ToJson() const;
  static LabelledPath FromJson(const JsonReader& r);
};
// Relabels a sub-policy episode's trace (Trace::subgoal set) with the
// expert on `target` (`config`'s teacher): a decision at every pose it
// visited, the last included (where it stopped, or where its cap ended it).
// The previous actions are the tokens a policy of `policy` was given
// (nn::PrevActionToken: a blocked forward with sense_blocked).
LabelledPath LabelSubgoalTrace(const DaggerConfig& config, const task::SubgoalTarget& target,
                               const task::Trace& trace, int question,
                               const expert::PlannerConfig& planner = {},
                               const nn::PolicyConfig& policy = {});

// The decisions of the warm start before an EQA spawn that a labelled
// master or PACMAN path replays as context (agent::WarmStart::
// kPreviousStep, the default): pose indices on the record's path, the
// previous choices and the expert's. Master: the plan steps before the
// spawn's; PACMAN: the planner decisions before the spawn.
struct DaggerContext {
  std::vector<int> path_poses, prev, targets;
};
DaggerContext ContextOf(BcModel model, const eqa::QuestionRecord& record, int spawn_index,
                        int max_repeats);

// One EQA episode's decisions of the model being trained, as the rollout
// took them (the decision hook's rows): the pose index in its trace, the
// previous choice (controller: the repeated action) and the choice.
struct TakenDecision {
  agent::DecisionBatch::Model model = agent::DecisionBatch::Model::kPlanner;
  int at = 0, prev = 0, choice = 0;
};
// Relabels an EQA episode of the master or PACMAN (`model`) with the
// planner's choices toward `goal`; false (and *out unset) where the
// planner finds no path from one of its decision poses.
// `answer_after_find_object`: DaggerConfig's (the master's label).
bool LabelEqaEpisode(BcModel model, const task::QuestionGoal& goal, const task::Trace& trace,
                     const std::vector<TakenDecision>& decisions, int question, int spawn_index,
                     int max_repeats, const expert::PlannerConfig& planner, LabelledPath* out,
                     bool answer_after_find_object = false);

// The rows a labelled path adds to the aggregate's features, in order: the
// context's path poses (master, PACMAN), then its own poses.
std::vector<sim::Pose> FeaturePoses(BcModel model, const eqa::Dataset& data, const LabelledPath& p,
                                    int max_repeats);

// The aggregate: `base` (the expert paths' features) with every labelled
// path appended as a record of its own (its question's tokens), and the
// decision sequences over all of them (the context as replayed, untrained
// decisions). `features` [rows, F] are the labelled paths' FeaturePoses in
// order.
void AppendLabelledPaths(const std::vector<LabelledPath>& paths, const torch::Tensor& features,
                         const eqa::Dataset& data, PathFeatures* pf,
                         std::vector<agent::DecisionSequence>* seqs,
                         BcModel model = BcModel::kSubPolicies, int max_repeats = 5);

struct DaggerRound {
  int iteration = 0;
  double beta = 1;
  int episodes = 0;
  int64_t env_steps = 0;        // actions and stops of this round's rollouts
  int64_t decisions = 0;        // states labelled this round
  // Fraction of the choices taken that the expert would take; round 0: of
  // the expert paths' choices that the teacher also makes.
  double agreement = 0;
  int64_t aggregate = 0;        // decisions trained on after this round (expert paths included)
  BcScores train;               // the last retraining epoch
  Json val;                     // sub-policies: success per task and spawn mode on val;
                                //   master, PACMAN: Table 1's navigation per T-k on val (greedy)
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

// DAgger on `model`, starting from `init` (its BC checkpoint). Writes
// `out` (that kind: every executor loads it) with the round whose
// validation score is best (sub-policies: mean success over tasks and spawn
// modes; master and PACMAN: mean %r_T, ending in the target's room, over
// the T-k spawns), and `<out>.last` after every round: weights, optimizer,
// every labelled path so far, the rounds' reports. The master runs on the
// sub-policies of `subpolicies` (required then). Rollouts: sub-policies
// from every train sub-policy step (and suitable rooms); master and PACMAN
// from every train question's T-k spawns, warm-started as evaluation does.
// Resumes from `<out>.last` when `resume`; the run records its inputs
// (dataset, `cnn_path`, `init`, `subpolicies` by checksum) and settings and
// refuses a resume under others.
DaggerReport TrainDagger(const eqa::Dataset& data, nn::MultitaskCnn cnn, const DaggerConfig& config,
                         const std::string& init, const std::string& out, bool resume,
                         bool progress, const std::string& cnn_path = "",
                         BcModel model = BcModel::kSubPolicies, const std::string& subpolicies = "");

}  // namespace nmc::train

#endif  // NMC_TRAIN_DAGGER_H_
