// The full EQA task as an environment: a question, a spawn on its expert
// path, an action cap, and progress measured as EQA measures it (House3D's
// connMap distance to the target object's region, the dataset's d0). The
// answer's reward is the caller's (it needs the VQA model, above this
// layer): FinishAnswer adds it. LibTorch-free.
#ifndef NMC_TASK_EQA_TASK_H_
#define NMC_TASK_EQA_TASK_H_

#include <memory>

#include "nmc/eqa/dataset.h"
#include "nmc/sim/nav.h"
#include "nmc/task/subgoal_task.h"

namespace nmc::task {

// EQA's episode cap (actions).
inline constexpr int kEqaMaxActions = 100;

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

// One EQA episode. Step moves the agent and pays the shaped reward (with
// `rewards`' collision penalty; stop ends the episode and pays nothing);
// the episode also ends after max_actions movement actions.
class EqaEpisode {
 public:
  EqaEpisode() = default;
  EqaEpisode(const sim::NavMap& nav, std::shared_ptr<const TargetDistance> distance,
             const RewardConfig& rewards, int max_actions = kEqaMaxActions);
  void Reset(const sim::Pose& spawn);
  TaskStep Step(int action);  // requires !done()
  // The answer's terminal reward: rewards.success if correct, else 0.
  double FinishAnswer(bool correct) const { return correct ? rewards_.success : 0.0; }
  const sim::Pose& pose() const { return pose_; }
  bool done() const { return done_; }
  bool stopped() const { return stopped_; }
  int actions() const { return actions_; }
  double distance() const { return distance_; }

 private:
  const sim::NavMap* nav_ = nullptr;
  std::shared_ptr<const TargetDistance> dist_;
  RewardConfig rewards_;
  int max_actions_ = kEqaMaxActions;
  sim::Pose pose_;
  double distance_ = 0;
  int actions_ = 0;
  bool done_ = true, stopped_ = false;
};

}  // namespace nmc::task

#endif  // NMC_TASK_EQA_TASK_H_
