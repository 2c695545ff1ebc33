#include "nmc/task/teacher.h"

#include <cmath>
#include <limits>

#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"

namespace nmc::task {

bool PlanFollower::Locate(const sim::Pose& pose) {
  if (next_ >= 0 && next_ < static_cast<int>(path_.poses.size()) && path_.poses[next_] == pose)
    return true;
  ++searches_;
  next_ = -1;
  if (!plan_(pose, &path_)) return false;
  NMC_CHECK(!path_.poses.empty() && path_.poses.size() == path_.actions.size());
  next_ = 0;
  return true;
}

int PlanFollower::Action(const sim::Pose& pose) {
  if (!Locate(pose)) return -1;
  return path_.actions[next_++];
}

bool PlanToSubgoal(const SubgoalTarget& target, const expert::PlannerConfig& config,
                   const sim::Pose& pose, expert::ExpertPath* path) {
  double slack_m = 0;
  switch (expert::SubgoalTask(target.goal().subgoal)) {
    case expert::Task::kExitRoom: slack_m = kDoorZoneM; break;
    case expert::Task::kFindObject: slack_m = kFindObjectSuccessM; break;
    default: break;
  }
  auto distance = [&](double x, double z) {
    const double d = target.DistanceAt(x, z);
    return d >= kUnreachedM ? std::numeric_limits<double>::infinity() : d;
  };
  return expert::PlanToRegion(target.nav(), pose, config, distance, slack_m,
                              [&](const sim::Pose& p) { return target.Success(p); }, path);
}

QuestionGoal::QuestionGoal(const sim::NavMap& nav, const eqa::QuestionRecord& record, bool facing)
    : nav_(&nav), record_(&record), facing_(facing) {
  const int o = record.question.target_object;
  NMC_CHECK(o >= 0 && o < static_cast<int>(nav.house().objects.size()));
  field_ = nav.ConnMapToObject(o);
}

bool QuestionGoal::Reached(const sim::Pose& pose) const {
  const sim::Object& o = nav_->house().objects[record_->question.target_object];
  if (nav_->house().RoomAt(pose.x, pose.z) != o.room) return false;
  if (o.Footprint().Distance(pose.x, pose.z) > kFindObjectSuccessM) return false;
  if (!facing_) return true;
  double dx, dz;
  sim::HeadingDirection(pose.heading, nav_->config().num_headings, &dx, &dz);
  const double ox = o.x - pose.x, oz = o.z - pose.z;
  const double len = std::hypot(ox, oz);
  if (len < 1e-9) return true;
  const double cos_half_fov = std::cos(0.5 * nav_->config().fov_deg * M_PI / 180.0);
  return (dx * ox + dz * oz) / len >= cos_half_fov;
}

bool QuestionGoal::Plan(const sim::Pose& pose, const expert::PlannerConfig& config,
                        expert::ExpertPath* path) const {
  auto distance = [this](double x, double z) {
    const float d = nav_->Lookup(field_, x, z);
    return std::isfinite(d) ? static_cast<double>(d) : std::numeric_limits<double>::infinity();
  };
  return expert::PlanToRegion(*nav_, pose, config, distance, kFindObjectSuccessM,
                              [this](const sim::Pose& p) { return Reached(p); }, path);
}

int MasterExpertSubgoal(const QuestionGoal& goal, const expert::PlannerConfig& config,
                        const sim::Pose& pose) {
  expert::ExpertPath path;
  if (!goal.Plan(pose, config, &path)) return -1;
  if (path.size() <= 1) return expert::kAnswerId;
  const expert::Plan plan =
      expert::LiftPath(goal.nav().house(), path, goal.record().question.target_object);
  return plan.steps.front().subgoal;
}

}  // namespace nmc::task
