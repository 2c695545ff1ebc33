// The paper's metrics: navigation (d0, dT, d_delta, d_min, %r_T, %r_e,
// %stop), answering (accuracy, MRR), sub-policy success (paper Table 2's
// criteria) and the IoU of subgoal sequences.
#ifndef NMC_EVAL_METRICS_H_
#define NMC_EVAL_METRICS_H_

#include <map>
#include <string>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/eqa/dataset.h"
#include "nmc/eval/trace.h"
#include "nmc/sim/nav.h"

namespace nmc::eval {

// Distance to a question's target object as EQA measures it and as the
// dataset's d0 is: House3D's connMap (sim::NavMap::ConnMapToObject).
class TargetDistance {
 public:
  TargetDistance(const sim::NavMap& nav, const eqa::QuestionRecord& record);
  // Metres from (x, z); the straight-line distance to the object's
  // footprint where the grid does not reach (x, z).
  double At(double x, double z) const;

 private:
  const sim::NavMap* nav_;
  sim::Rect target_;
  sim::DistanceField to_object_;
};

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

// Whether a sub-policy episode for `step` of `record`'s plan ended in
// success (paper Table 2): exit-room stopped in the room the expert went on
// to; find-room stopped in a room of the argument's type; find-object
// stopped within 0.75 m of an object of the argument's type. A run that
// hit its action cap without stopping fails.
inline constexpr double kFindObjectSuccessM = 0.75;
bool SubgoalSuccess(const sim::House& house, const eqa::QuestionRecord& record,
                    const expert::PlanStep& step, const sim::Pose& final_pose, bool stopped);

// Intersection over union of two subgoal sequences as multisets:
// sum over subgoals of min(count in a, count in b) over the sum of max.
// 1 for two empty sequences.
double SequenceIou(const std::vector<int>& a, const std::vector<int>& b);

// Distance (metres) from (x, z) to an axis-aligned rectangle (0 inside).
double DistanceToRect(const sim::Rect& r, double x, double z);

}  // namespace nmc::eval

#endif  // NMC_EVAL_METRICS_H_
