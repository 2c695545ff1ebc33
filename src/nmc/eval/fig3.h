// Fig. 3 of the paper from the RL trainer's histories: the sub-policies'
// success during reinforcement fine-tuning, BC+A3C against A3C from scratch
// (averaged over seeds, with min-max bands), with the BC policy and the
// random agent as reference levels (Fig. 3a-c, one panel per task), and the
// master's behaviour-cloning loss per epoch (Fig. 3d).
//
// Inputs are the files the rest of the pipeline writes:
//   <ckpt>.history.json   by nmc train rl (train/rl.cc): model, task,
//                         inputs.init, evaluations[{env_steps, updates,
//                         success_suitable_room, success_expert_step, ...}]
//   eval_subpolicies.json by nmc eval subpolicies: "suitable-room"."random"
//                         .<task>.success_pct (and "random".<task> for the
//                         expert-step protocol)
//   the BC master checkpoint, whose header's state.history holds
//                         [{epoch, train_loss, val_loss, ...}] (train/bc.cc)
#ifndef NMC_EVAL_FIG3_H_
#define NMC_EVAL_FIG3_H_

#include <cstdint>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/expert/lifting.h"

namespace nmc::eval {

// One evaluation of an RL run on validation (success in percent, 0..100).
struct HistoryPoint {
  int64_t env_steps = 0;
  int64_t updates = 0;
  // From a spawn in a suitable room (the paper's protocol).
  double success_suitable_room = 0;
  int64_t episodes_suitable_room = 0;
  // From the expert's own spawn for the subgoal.
  double success_expert_step = 0;
  int64_t episodes_expert_step = 0;
};

// A sub-policy RL run as Fig. 3 reads it.
struct RunHistory {
  std::string path;      // the file it came from
  expert::Task task = expert::Task::kExitRoom;  // the sub-policy task trained
  bool from_bc = false;  // inputs.init non-empty: BC+A3C, else A3C
  // At least one; env_steps non-decreasing.
  std::vector<HistoryPoint> evaluations;
};

// Reads a <ckpt>.history.json of a sub-policy run. Throws InputError naming
// the file and the field if it is missing, is not a sub-policy run (model
// must be "subpolicies"), has a task outside 0..2, has no evaluations, or an
// evaluation lacks a field or goes back in env steps.
RunHistory LoadRunHistory(const std::string& path);

// "exit-room", "find-room" or "find-object" (the names of the eval reports).
const char* Fig3TaskName(int task);
// "BC+A3C" or "A3C".
const char* Fig3RegimeName(bool from_bc);

// One point of a regime's averaged curve: runs aligned by evaluation index
// (runs of one regime evaluate at about the same env steps), `runs` of them
// reaching it.
struct Fig3Point {
  double env_steps = 0;               // mean over the runs
  double mean = 0, min = 0, max = 0;  // suitable-room success, percent
  // Expert-step success, percent.
  double expert_step_mean = 0, expert_step_min = 0, expert_step_max = 0;
  int runs = 0;
};

// Averages `runs` (one task and regime) point by point. A point's runs must
// agree on env steps within half the gap to the neighbouring points, else
// InputError names the file and evaluation that does not (runs with
// different evaluation schedules cannot be averaged by index).
std::vector<Fig3Point> AverageRuns(const std::vector<RunHistory>& runs);

// What WriteFig3 reads; empty paths leave that part out.
struct Fig3Inputs {
  // Sub-policy RL histories, any tasks and regimes.
  std::vector<std::string> histories;
  std::string random_eval;  // nmc eval subpolicies report: the random level
  std::string master_bc;    // BC master checkpoint: Fig. 3d
};

// Writes into `out_dir` (created if missing), each file atomically:
//   fig3_<task>.csv   regime, env_steps, mean, min, max, runs,
//                     expert_step_mean, expert_step_min, expert_step_max
//                     (one row per evaluation point and regime)
//   fig3_<task>.png   BC+A3C and A3C with min-max bands; BC (the mean of
//                     the BC+A3C runs' evaluations at env step 0) and random
//                     as horizontal lines
//   fig3d_master_bc.csv/.png   epoch, train_loss, val_loss (with master_bc)
//   fig3.json         the summary it returns: per task and regime the final
//                     point (the last one every run of the regime reaches:
//                     env_steps, mean, min, max, runs; and as "last" the
//                     curve's end, however few runs reach it), the BC and
//                     random levels, the input files and the files written.
// Throws InputError naming the file and field on bad input: no histories, a
// missing or malformed file, the same file twice, a random report without
// the suitable-room protocol, a checkpoint that is not a BC master's.
Json WriteFig3(const Fig3Inputs& inputs, const std::string& out_dir);

}  // namespace nmc::eval

#endif  // NMC_EVAL_FIG3_H_
