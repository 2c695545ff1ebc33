// How an expert path decomposes into each model's decisions (paper sec.
// 3.2 and EQA's PACMAN): the sub-policy and argument a subgoal runs as,
// the master's decisions at subgoal boundaries, each sub-policy's actions
// ending in stop, and PACMAN's planner and controller decisions. Behaviour
// cloning trains on these; the executors replay them to warm-start the
// agents before a spawn.
#ifndef NMC_AGENT_DECOMPOSE_H_
#define NMC_AGENT_DECOMPOSE_H_

#include <vector>

#include "nmc/core/rng.h"
#include "nmc/eqa/dataset.h"
#include "nmc/expert/lifting.h"

namespace nmc::agent {

// The sub-policy a subgoal runs as: its task and its argument index
// (exit-room 0, find-room the room type, find-object the object type).
struct SubgoalRun {
  expert::Task task = expert::Task::kExitRoom;
  int argument = 0;
};
// Requires a subgoal other than answer.
SubgoalRun SubPolicyOf(int subgoal);

// PACMAN's view of a flat action sequence (ending in stop): the planner
// decides at plan_pose[i] (pose index) to take plan_action[i]; after each
// step of a repeat the controller decides at ctrl_pose[j] whether to
// continue ctrl_action[j] (the planner decision ctrl_parent[j] chose it):
// ctrl_target[j] is kControllerContinue or kControllerStop. A planner
// action is taken at most max_repeats times in a row; after the last
// allowed repeat control returns to the planner without a controller call.
struct PacmanDecisions {
  std::vector<int> plan_pose, plan_action;
  std::vector<int> ctrl_pose, ctrl_action, ctrl_parent, ctrl_target;
};
PacmanDecisions SplitPacman(const std::vector<int>& actions, int max_repeats);

// One model's decisions along one expert path: the image (a pose index on
// the question's expert path) and the previous choice at each decision,
// and the expert's choice. Sub-policy sequences carry their task and
// argument; PACMAN sequences carry the controller decisions too.
struct DecisionSequence {
  int record = 0;  // index into the split's records
  expert::Task task = expert::Task::kAnswer;  // sub-policies: the task
  int argument = 0;
  std::vector<int> poses, prev, targets;
  // Decisions before this one are context only (replayed, not trained on):
  // a mid-step master sequence trains on its last decision alone.
  int first_trained = 0;
  PacmanDecisions pacman;
  // Master: mid-step decisions branched off this sequence (BcConfig::
  // master_mid_step_branch): decision branch_step[i] taken at pose
  // branch_pose[i] instead of the boundary's, from the state after the
  // decisions before it, with the boundary's prev input; label
  // branch_target[i].
  std::vector<int> branch_step, branch_pose, branch_target;
};
// Master: one decision per plan step at the step's start pose (answer at
// the last pose); prev is the previous subgoal (kStartSubgoal first).
DecisionSequence MasterSequence(const eqa::QuestionRecord& r, int record);
// Master decisions inside plan steps (what the previous-step warm start
// asks of the master, docs/evaluation.md): for each plan step other than answer with
// poses strictly inside it, up to `points` distinct inside poses drawn with
// `rng`; each is a sequence of the decisions at the boundaries before the
// step (context) and one decision at the inside pose whose previous subgoal
// is the previous step's (kStartSubgoal in the first step) and whose label
// is the step's own subgoal.
std::vector<DecisionSequence> MasterMidStepSequences(const eqa::QuestionRecord& r, int record,
                                                     int points, Rng* rng);
// The mid-step sequences of `boundary` (MasterMidStepSequences of the same
// record) as branches of it: the same decisions, each computed from the
// boundary sequence's state instead of a replay of its context.
void AttachMidStepBranches(const std::vector<DecisionSequence>& mid, DecisionSequence* boundary);
// Sub-policies: one sequence per plan step other than answer, its actions
// ending in stop; prev is the previous action (kStartAction first).
std::vector<DecisionSequence> SubPolicySequences(const eqa::QuestionRecord& r, int record);
// PACMAN: the planner decisions as poses/prev/targets and the controller's
// in `pacman`.
DecisionSequence PacmanSequence(const eqa::QuestionRecord& r, int record, int max_repeats);

}  // namespace nmc::agent

#endif  // NMC_AGENT_DECOMPOSE_H_
