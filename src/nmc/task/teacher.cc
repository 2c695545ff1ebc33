#include "nmc/task/teacher.h"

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

bool PlanFollower::PlanFrom(const sim::Pose& pose, expert::ExpertPath* rest) {
  if (!Locate(pose)) return false;
  rest->poses.assign(path_.poses.begin() + next_, path_.poses.end());
  rest->actions.assign(path_.actions.begin() + next_, path_.actions.end());
  return true;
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

QuestionGoal::QuestionGoal(const sim::NavMap& nav, const eqa::QuestionRecord& record,
                           double radius_m)
    : nav_(&nav), record_(&record) {
  NMC_CHECK(!record.path.poses.empty());
  const sim::Pose& end = record.path.poses.back();
  goal_.x = end.x;
  goal_.z = end.z;
  goal_.heading = end.heading;
  goal_.radius_m = radius_m;
  field_ = nav.DistanceTo(expert::GoalCells(nav, goal_));
}

bool QuestionGoal::Plan(const sim::Pose& pose, const expert::PlannerConfig& config,
                        expert::ExpertPath* path) const {
  return expert::PlanPath(*nav_, pose, goal_, config, path, &field_);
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
