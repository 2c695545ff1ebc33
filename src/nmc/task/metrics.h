// The paper's metrics: navigation (d0, dT, d_delta, d_min, %r_T, %r_e,
// %stop), answering (accuracy, MRR), sub-policy success (paper Table 2's
// criteria) and the IoU of subgoal sequences.
#ifndef NMC_TASK_METRICS_H_
#define NMC_TASK_METRICS_H_

#include <map>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/eqa/dataset.h"
#include "nmc/task/trace.h"
#include "nmc/sim/nav.h"
#include "nmc/task/eqa_task.h"

namespace nmc::task {

struct EpisodeMetrics {
  double d0 = 0, dT = 0, d_delta = 0, d_min = 0;  // metres
  bool reached_room = false;  // r_T: ends in the target's room
  bool entered_room = false;  // r_e: entered it at some point
  bool stopped = false;
  bool correct = false;
  double reciprocal_rank = 0;
};
EpisodeMetrics ScoreEpisode(const sim::House& house, const eqa::QuestionRecord& record,
                            const TargetDistance& dist, const Trace& trace);

// Means over episodes; percentages for the flags (0..100).
struct MetricMeans {
  int count = 0;
  double d0 = 0, dT = 0, d_delta = 0, d_min = 0;
  double r_T = 0, r_e = 0, stop = 0, accuracy = 0, mrr = 0;
  Json ToJson() const;
};
MetricMeans Average(const std::vector<EpisodeMetrics>& m);
// A Table 1 row as ToJson wrote it: {"T-10": {...}, "T-30": ..., ...}
// (other fields ignored).
std::map<int, MetricMeans> MetricRowFromJson(const JsonReader& r);

// Per-episode values of one T-k column, in episode order, as Table 1 rows
// store them (table1.json "episodes"): {"question": [ids], "dT": [...],
// "d_delta", "d_min", "d0", "correct" (0/1), "r_T", "stop", "rr"}.
struct EpisodeColumn {
  std::vector<int> question;
  std::vector<EpisodeMetrics> metrics;
};
Json EpisodeColumnToJson(const EpisodeColumn& c);
EpisodeColumn EpisodeColumnFromJson(const JsonReader& r);

// 95% percentile-bootstrap intervals (10,000 resamples) over the column's
// episodes (one per question at a T-k) of the mean dT, d_delta, d_min, of
// accuracy, %r_T and %stop (percent) and of MRR: {"dT": {"n", "mean",
// "lo", "hi"}, ...}.
Json MetricIntervals(const EpisodeColumn& c, uint64_t seed = 1);

// The paired bootstrap of two rows (a - b) on the episodes they share
// (same question at the same T-k; table1.json rows as `nmc eval eqa` wrote
// them, with "episodes"): per T-k, {"pairs", and for each metric of
// MetricIntervals an interval of the mean difference with "p_not_above",
// the share of resamples where a - b <= 0 (for dT, where lower is better,
// that is the share where a ends closer)}. Throws InputError naming the
// readers' source if a row has no per-episode values or they share no
// episode, or the rows record other datasets or splits (CheckComparable).
Json PairedComparison(const JsonReader& a, const JsonReader& b, uint64_t seed = 1);

// Table 1's files and the rows they merge: task/table1.h.
// Throws InputError naming `a` and `b` unless the two rows record the same
// dataset and split (rows of older tables that record neither pass).
void CheckComparable(const JsonReader& a, const JsonReader& b);

// Intersection over union of two subgoal sequences as multisets:
// sum over subgoals of min(count in a, count in b) over the sum of max.
// 1 for two empty sequences.
double SequenceIou(const std::vector<int>& a, const std::vector<int>& b);
// Order-aware IoU: the longest common subsequence L over |a| + |b| - L, so
// the same subgoals in another order score lower. 1 for two empty ones.
double OrderedSequenceIou(const std::vector<int>& a, const std::vector<int>& b);


}  // namespace nmc::task

#endif  // NMC_TASK_METRICS_H_
