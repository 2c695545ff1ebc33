#include "nmc/task/eqa_task.h"

#include <cmath>

#include "nmc/core/check.h"

namespace nmc::task {

TargetDistance::TargetDistance(const sim::NavMap& nav, const eqa::QuestionRecord& record)
    : nav_(&nav),
      target_(nav.house().objects.at(record.question.target_object).Footprint()),
      to_object_(nav.ConnMapToObject(record.question.target_object)) {}

double TargetDistance::At(double x, double z) const {
  const float d = nav_->Lookup(to_object_, x, z);
  return std::isfinite(d) ? d : target_.Distance(x, z);
}

EqaEpisode::EqaEpisode(const sim::NavMap& nav, std::shared_ptr<const TargetDistance> distance,
                       const RewardConfig& rewards, int max_actions)
    : nav_(&nav), dist_(std::move(distance)), rewards_(rewards), max_actions_(max_actions) {
  NMC_CHECK(dist_ && max_actions_ >= 1);
}

void EqaEpisode::Reset(const sim::Pose& spawn) {
  NMC_CHECK(nav_);
  pose_ = spawn;
  distance_ = dist_->At(spawn.x, spawn.z);
  actions_ = 0;
  done_ = stopped_ = false;
}

TaskStep EqaEpisode::Step(int action) {
  NMC_CHECK_MSG(!done_, "step after the episode ended");
  NMC_CHECK(action >= 0 && action < sim::kNumActions);
  TaskStep s;
  if (action == sim::kStop) {
    done_ = stopped_ = s.done = true;
    return s;
  }
  const sim::StepOutcome out = nav_->Step(pose_, action);
  const double d = dist_->At(out.pose.x, out.pose.z);
  s.collided = out.collided;
  s.reward = ShapedReward(rewards_, nav_->config().step_m, distance_, d, out.collided);
  pose_ = out.pose;
  distance_ = d;
  if (++actions_ >= max_actions_) done_ = s.done = true;
  return s;
}

}  // namespace nmc::task
