// The evaluations of the paper: sub-policy success per task (Fig. 3), the
// master's subgoal-sequence IoU, and full EQA from the T-10/30/50 spawns
// (Table 1).
#ifndef NMC_EVAL_EVALUATE_H_
#define NMC_EVAL_EVALUATE_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nmc/eqa/dataset.h"
#include "nmc/agent/episodes.h"
#include "nmc/agent/executor.h"
#include "nmc/agent/features.h"
#include "nmc/agent/models.h"
#include "nmc/env/worlds.h"
#include "nmc/task/metrics.h"
#include "nmc/task/trace.h"

namespace nmc::eval {

// Evaluation runs agents on the agent layer's episode sets and scores the
// task layer's traces.
using agent::EpisodeSpec;
using task::EpisodeMetrics;
using task::MetricMeans;
using task::SubgoalSpan;
using task::Trace;

// The master's predicted subgoal sequences on `split`, teacher-forced along
// the expert's lifted trajectory (the paper's "assuming perfect
// sub-policies"): the argmax at every boundary state, given the true
// history. Returns the mean SequenceIou against the ground truth and the
// per-decision accuracy.
struct MasterScores {
  double iou = 0;
  double accuracy = 0;
  int questions = 0;
};
MasterScores EvaluateMaster(const eqa::Dataset& data, eqa::Split split,
                            agent::PolicyBundle policies,
                            agent::FeatureExtractor* features, const env::Worlds& worlds);

// The master free-running from the start of each question's expert path
// (no warm start), each of its subgoals executed by an expert (the ideal
// sub-policies, task::IdealAction): the mean order-aware IoU
// (OrderedSequenceIou) and the multiset IoU of its subgoal sequence
// against the ground-truth plan, answer left out of both.
struct FreeMasterScores {
  double ordered_iou = 0;
  double multiset_iou = 0;
  int questions = 0;
};
FreeMasterScores EvaluateFreeMaster(const eqa::Dataset& data, eqa::Split split,
                                    agent::PolicyBundle policies,
                                    agent::FeatureExtractor* features,
                                    const env::Worlds& worlds);

// A file name for a Table 1 row: "NMC (BC+A3C)" -> "nmc_bc_a3c".
std::string RowSlug(const std::string& label);
// Checks the labels of the rows a run adds to `table` (Table 1 JSON, read
// from `table_path`) before any episode: each must give a non-empty file
// name (RowSlug) of at most kMaxRowSlug characters, and no two rows, new or
// already in the table, may share one ("Run A+B" and "run a b" would write
// one traces file). Throws InputError naming `flag` and both labels.
inline constexpr size_t kMaxRowSlug = 200;
void CheckRowLabels(const Json& table, const std::vector<std::string>& labels,
                    const std::string& table_path, const std::string& flag);

// The checkpoints and data of one Table 1 row.
struct Table1RowSource {
  std::string data;      // the dataset directory (--data)
  std::string split;     // "train" | "val" | "test"
  std::string cnn, vqa;  // checkpoint files
  agent::AgentCheckpoints policies;
  double seconds = 0;    // the run's wall time
};
// One row of Table 1 (task/table1.h) from an agent's episodes on `specs`
// (traces in the same order, answered): per T-k the means, their
// bootstrap intervals over questions ("ci95") and the per-episode columns
// with the subgoal calls ("episodes"); the agent, dataset checksum, split,
// warm start, executor settings and every checkpoint with its checksum (an
// ideal part or an expert master named as such). `means` receives the
// row's means per T-k.
Json MakeTable1Row(const eqa::Dataset& data, const std::vector<EpisodeSpec>& specs,
                   const std::vector<Trace>& traces, const std::string& agent,
                   const agent::ExecutorConfig& ec, const Table1RowSource& source,
                   std::map<int, task::MetricMeans>* means);

// Table 1 as text: one row per agent, columns d0, dT, d_delta, d_min, %r_T,
// %r_e, %stop, accuracy and MRR at T-10 / T-30 / T-50.
std::string FormatTable(const std::map<std::string, std::map<int, task::MetricMeans>>& rows);

}  // namespace nmc::eval

#endif  // NMC_EVAL_EVALUATE_H_
