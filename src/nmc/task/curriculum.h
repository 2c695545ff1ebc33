// The paper's spawn curriculum (sec. 3.3): spawns are drawn uniformly along
// an expert trajectory s_0 .. s_T among [s_0 .. s_{alpha T}]; alpha starts
// at 1 and is multiplied by 0.9 each time the success rate crosses 40%, so
// spawns move away from the goal as the policy improves. The success-rate
// window and how often it is checked are ours (the paper does not say).
#ifndef NMC_TASK_CURRICULUM_H_
#define NMC_TASK_CURRICULUM_H_

#include <cstdint>
#include <deque>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/core/rng.h"

namespace nmc::task {

struct CurriculumConfig {
  double alpha = 1.0;      // initial alpha (paper: 1.0)
  double decay = 0.9;      // alpha *= decay on each crossing (paper: 0.9)
  double threshold = 0.4;  // success rate that counts as crossing (paper: 40%)
  int window = 200;        // episodes the success rate is measured over (ours)
  int check_every = 50;    // episodes between checks once the window is full (ours)
  double min_alpha = 0.0;  // alpha never falls below this
};
const FieldTable<CurriculumConfig>& CurriculumConfigFields();
Json CurriculumConfigToJson(const CurriculumConfig& c);
CurriculumConfig CurriculumConfigFromJson(const JsonReader& r);

class Curriculum {
 public:
  explicit Curriculum(const CurriculumConfig& config = {});
  double alpha() const { return alpha_; }
  // A state index uniform in [first, first + floor(alpha * (last - first))].
  int SampleIndex(int first, int last, Rng* rng) const;
  // Records one finished episode (at env step `env_steps` of training) and
  // applies the crossing rule; returns true iff alpha changed. After a
  // change the window starts empty, so the rate must cross again.
  bool Record(bool success, int64_t env_steps);
  // Success rate over the current window (0 if empty).
  double Rate() const;

  struct Change {
    int64_t episodes = 0, env_steps = 0;
    double rate = 0, alpha = 0;  // the rate that crossed, alpha after the change
  };
  const std::vector<Change>& history() const { return history_; }
  int64_t episodes() const { return episodes_; }

  // The whole state (alpha, window, history), for resuming.
  Json ToJson() const;
  void LoadState(const JsonReader& r);

 private:
  CurriculumConfig config_;
  double alpha_;
  std::deque<bool> window_;
  int since_check_ = 0;
  int64_t episodes_ = 0;
  std::vector<Change> history_;
};

}  // namespace nmc::task

#endif  // NMC_TASK_CURRICULUM_H_
