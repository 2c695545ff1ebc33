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
#include "nmc/eval/executor.h"
#include "nmc/eval/metrics.h"

namespace nmc::eval {

// One HouseWorld per dataset house, looked up by house name.
class Worlds {
 public:
  Worlds(const eqa::Dataset& data, int image_size);
  const env::HouseWorld& Of(const std::string& house) const;
  const std::vector<std::unique_ptr<env::HouseWorld>>& all() const { return worlds_; }

 private:
  std::vector<std::unique_ptr<env::HouseWorld>> worlds_;
  std::map<std::string, const env::HouseWorld*> by_name_;
};

// Where sub-policy evaluation episodes start.
enum class SubgoalSpawns : int {
  kExpertStep = 0,  // at the plan step's first pose on the expert path
  // The paper's: a random free pose (random heading) in the room the
  // subgoal is called in, which is a suitable room by construction
  // (find-object[sofa] in the room with the sofa, exit-room in a room with
  // one way on); one per plan step, seeded.
  kSuitableRoom,
};
const char* SubgoalSpawnsName(SubgoalSpawns s);  // "expert-step", "suitable-room"

// Sub-policy episodes: one per plan step (other than answer) of every
// question of `split` (optionally of one task only: 0 exit-room, 1
// find-room, 2 find-object; -1 all), each with its task-layer target from
// `cache`.
std::vector<EpisodeSpec> SubgoalEpisodes(const eqa::Dataset& data, eqa::Split split,
                                         const Worlds& worlds, task::TargetCache* cache,
                                         SubgoalSpawns spawns = SubgoalSpawns::kExpertStep,
                                         int only_task = -1, uint64_t seed = 1);

struct TaskSuccess {
  int episodes = 0;
  int successes = 0;
  int stopped = 0;  // ended by the policy's own stop (not the cap)
  double Rate() const { return episodes ? 100.0 * successes / episodes : 0; }
};
// Success per task (0 exit-room, 1 find-room, 2 find-object) of traces of
// SubgoalEpisodes, as the task layer judged them (trace.success).
std::vector<TaskSuccess> ScoreSubgoals(const eqa::Dataset& data,
                                       const std::vector<EpisodeSpec>& specs,
                                       const std::vector<Trace>& traces);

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
                            train::PolicyBundle policies,
                            train::FeatureExtractor* features, const Worlds& worlds);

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
                                    train::PolicyBundle policies,
                                    train::FeatureExtractor* features, const Worlds& worlds);

// EQA episodes of `split` from every stored T-k spawn.
std::vector<EpisodeSpec> EqaEpisodes(const eqa::Dataset& data, eqa::Split split,
                                     const Worlds& worlds);

// Metrics of EqaEpisodes traces per k, episode by episode.
std::map<int, EpisodeColumn> ScoreEqaEpisodes(const eqa::Dataset& data,
                                              const std::vector<EpisodeSpec>& specs,
                                              const std::vector<Trace>& traces);
// The same averaged per k.
std::map<int, MetricMeans> ScoreEqa(const eqa::Dataset& data,
                                    const std::vector<EpisodeSpec>& specs,
                                    const std::vector<Trace>& traces);

// A file name for a Table 1 row: "NMC (BC+A3C)" -> "nmc_bc_a3c".
std::string RowSlug(const std::string& label);

// Table 1 as text: one row per agent, columns d0, dT, d_delta, d_min, %r_T,
// %r_e, %stop, accuracy and MRR at T-10 / T-30 / T-50.
std::string FormatTable(const std::map<std::string, std::map<int, MetricMeans>>& rows);

}  // namespace nmc::eval

#endif  // NMC_EVAL_EVALUATE_H_
