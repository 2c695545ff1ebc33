#include "nmc/task/subgoal_task.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"

namespace nmc::task {

namespace {
// Stands in for "unreachable" so that rewards stay finite.
constexpr double kFarM = kUnreachedM;
}  // namespace

const FieldTable<RewardConfig>& RewardConfigFields() {
  using C = RewardConfig;
  static const FieldTable<C> t =
      FieldTable<C>("RewardConfig", "reward setting")
          .Real("success", &C::success, Range::AtLeast(0), "terminal reward on success (paper: 1)")
          .Real("progress_per_step", &C::progress_per_step, Range::AtLeast(0),
                "shaped reward for one step_m of progress (ours)")
          .Real("collision", &C::collision, Range::AtLeast(0),
                "subtracted per blocked forward move (paper: 0.02)");
  return t;
}
Json RewardConfigToJson(const RewardConfig& c) { return RewardConfigFields().ToJson(c); }
RewardConfig RewardConfigFromJson(const JsonReader& r) { return RewardConfigFields().FromJson(r); }

SubgoalGoal GoalOfPlanStep(const sim::House& house, const eqa::QuestionRecord& record,
                           const expert::PlanStep& step) {
  const expert::ExpertPath& path = record.path;
  NMC_CHECK(step.start >= 0 && step.end < static_cast<int>(path.poses.size()));
  SubgoalGoal g;
  g.subgoal = step.subgoal;
  const sim::Pose& from = path.poses[step.start];
  g.start_room = house.RoomAt(from.x, from.z);
  switch (expert::SubgoalTask(step.subgoal)) {
    case expert::Task::kExitRoom: {
      const sim::Pose& to = path.poses[step.end];
      g.exit_room = house.RoomAt(to.x, to.z);
      // The door between the two rooms nearest to where the path crossed.
      const sim::Pose& before = path.poses[std::max(step.start, step.end - 1)];
      const double cx = 0.5 * (before.x + to.x), cz = 0.5 * (before.z + to.z);
      double best = std::numeric_limits<double>::infinity();
      for (int d : house.DoorsOf(g.start_room)) {
        const sim::Door& door = house.doors[d];
        if (door.room_a != g.exit_room && door.room_b != g.exit_room) continue;
        const double dist = std::hypot(door.CenterX() - cx, door.CenterZ() - cz);
        if (dist < best) {
          best = dist;
          g.exit_door = d;
        }
      }
      break;
    }
    case expert::Task::kFindObject:
      g.object = record.question.target_object;
      break;
    default: break;
  }
  return g;
}

SubgoalTarget::SubgoalTarget(const sim::NavMap& nav, const SubgoalGoal& goal)
    : nav_(&nav), goal_(goal) {
  const sim::House& house = nav.house();
  NMC_CHECK(goal.start_room >= -1 && goal.start_room < static_cast<int>(house.rooms.size()));
  std::vector<int> cells;
  const std::string name = expert::SubgoalName(goal.subgoal);
  switch (expert::SubgoalTask(goal.subgoal)) {
    case expert::Task::kExitRoom: {
      NMC_CHECK_MSG(goal.start_room >= 0, "exit-room needs a start room");
      for (int d : house.DoorsOf(goal.start_room)) {
        if (goal.exit_door >= 0 && d != goal.exit_door) continue;
        const sim::Door& door = house.doors[d];
        const int beyond = door.room_a == goal.start_room ? door.room_b : door.room_a;
        const sim::Rect seg{std::min(door.x0, door.x1), std::min(door.z0, door.z1),
                            std::max(door.x0, door.x1), std::max(door.z0, door.z1)};
        for (int c : nav.CellsNear(seg, kDoorZoneM)) {
          double x, z;
          nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
          if (house.RoomAt(x, z) == beyond) cells.push_back(c);
        }
      }
      field_ = nav.DistanceTo(cells);
      break;
    }
    case expert::Task::kFindRoom: {
      const int type = expert::SubgoalArgument(goal.subgoal);
      for (int r = 0; r < static_cast<int>(house.rooms.size()); ++r) {
        if (r == goal.start_room || static_cast<int>(house.rooms[r].type) != type) continue;
        const std::vector<int> in = nav.CellsInRoom(r);
        cells.insert(cells.end(), in.begin(), in.end());
      }
      field_ = nav.DistanceTo(cells);
      break;
    }
    case expert::Task::kFindObject: {
      const int type = expert::SubgoalArgument(goal.subgoal);
      for (int o = 0; o < static_cast<int>(house.objects.size()); ++o) {
        const bool wanted = goal.object >= 0
                                ? o == goal.object
                                : house.objects[o].type == type && house.objects[o].room == goal.start_room;
        if (!wanted) continue;
        const std::vector<int> region = nav.ObjectRegionCells(o);
        cells.insert(cells.end(), region.begin(), region.end());
      }
      field_ = nav.ConnMapTo(cells);
      break;
    }
    case expert::Task::kAnswer:
      NMC_CHECK_MSG(false, "answer is not a navigation subgoal");
  }
  if (cells.empty())
    ThrowInputError(house.name, "subgoal", name + " has no target cells in room " +
                                               std::to_string(goal.start_room));
}

double SubgoalTarget::DistanceAt(double x, double z) const {
  const float d = nav_->Lookup(field_, x, z);
  return std::isfinite(d) ? d : kFarM;
}

bool SubgoalTarget::Success(const sim::Pose& pose) const {
  const sim::House& house = nav_->house();
  const int here = house.RoomAt(pose.x, pose.z);
  if (here < 0) return false;
  switch (expert::SubgoalTask(goal_.subgoal)) {
    case expert::Task::kExitRoom:
      return here != goal_.start_room && (goal_.exit_room < 0 || here == goal_.exit_room);
    case expert::Task::kFindRoom:
      return here != goal_.start_room &&
             static_cast<int>(house.rooms[here].type) == expert::SubgoalArgument(goal_.subgoal);
    case expert::Task::kFindObject:
      for (const sim::Object& o : house.objects)
        if (o.type == expert::SubgoalArgument(goal_.subgoal) && o.room == here &&
            o.Footprint().Distance(pose.x, pose.z) <= kFindObjectSuccessM)
          return true;
      return false;
    case expert::Task::kAnswer: return false;
  }
  return false;
}

std::shared_ptr<const SubgoalTarget> TargetCache::Get(const sim::NavMap& nav,
                                                      const SubgoalGoal& goal) {
  const auto key = std::make_pair(&nav, goal);
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
  }
  // Built outside the lock: two threads may build the same target once each.
  auto t = std::make_shared<const SubgoalTarget>(nav, goal);
  std::lock_guard<std::mutex> lock(mu_);
  if (cache_.size() >= max_entries_) cache_.clear();
  // If another thread stored one meanwhile, everyone shares that one.
  return cache_.emplace(key, t).first->second;
}

size_t TargetCache::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return cache_.size();
}

int IdealAction(const SubgoalTarget& target, const sim::Pose& pose) {
  if (target.Success(pose)) return sim::kStop;
  const sim::NavMap& nav = target.nav();
  const int n = nav.config().num_headings;
  double best = target.DistanceAt(pose.x, pose.z) - 1e-6;
  int best_h = -1;
  for (int k = 0; k < n; ++k) {
    // Headings in order of turning distance from the current one, so that
    // ties go to the nearest (the current heading first).
    const int h = (pose.heading + (k % 2 ? (k + 1) / 2 : n - k / 2)) % n;
    const sim::StepOutcome out = nav.Step({pose.x, pose.z, h}, sim::kForward);
    if (out.collided) continue;
    const double d = target.DistanceAt(out.pose.x, out.pose.z);
    if (d < best) {
      best = d;
      best_h = h;
    }
  }
  if (best_h < 0) return sim::kStop;
  if (best_h == pose.heading) return sim::kForward;
  const int right = (best_h - pose.heading + n) % n;  // kTurnRight increments the heading
  return right <= n / 2 ? sim::kTurnRight : sim::kTurnLeft;
}

int LookaheadAction(const SubgoalTarget& target, const sim::Pose& pose) {
  if (target.Success(pose)) return sim::kStop;
  const sim::NavMap& nav = target.nav();
  const double step_m = nav.config().step_m;
  const int n = nav.config().num_headings;
  const double here = target.DistanceAt(pose.x, pose.z);
  double best = std::numeric_limits<double>::infinity();
  int best_h = -1, open_h = -1;
  for (int k = 0; k < n; ++k) {
    // Headings in order of turning distance from the current one (ties go
    // to the nearest, the current heading first).
    const int h = (pose.heading + (k % 2 ? (k + 1) / 2 : n - k / 2)) % n;
    const sim::StepOutcome out = nav.Step({pose.x, pose.z, h}, sim::kForward);
    if (out.collided) continue;
    if (open_h < 0) open_h = h;
    const double d = target.DistanceAt(out.pose.x, out.pose.z);
    if (d >= here - 1e-6) continue;  // only moves that descend the field
    const int turns = k % 2 ? (k + 1) / 2 : k / 2;
    const double cost = turns + 1 + d / step_m;
    if (cost < best - 1e-9) {
      best = cost;
      best_h = h;
    }
  }
  // No descending move (a pocket of the field): toward the nearest free
  // heading; boxed in: turn until a way opens.
  if (best_h < 0) best_h = open_h;
  if (best_h < 0) return sim::kTurnLeft;
  if (best_h == pose.heading) return sim::kForward;
  const int right = (best_h - pose.heading + n) % n;  // kTurnRight increments the heading
  return right <= n / 2 ? sim::kTurnRight : sim::kTurnLeft;
}

sim::Pose RandomPoseInRoom(const sim::NavMap& nav, int room, Rng* rng) {
  const std::vector<int> cells = nav.CellsInRoom(room);
  NMC_CHECK_MSG(!cells.empty(), "room " << room << " has no free cell");
  const int c = cells[rng->UniformInt(0, static_cast<int>(cells.size()) - 1)];
  sim::Pose p;
  nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &p.x, &p.z);
  p.heading = rng->UniformInt(0, nav.config().num_headings - 1);
  return p;
}

double ShapedReward(const RewardConfig& rewards, double step_m, double d_before,
                    double d_after, bool collided) {
  double r = rewards.progress_per_step * (d_before - d_after) / step_m;
  if (collided) r -= rewards.collision;
  return r;
}

SubgoalEpisode::SubgoalEpisode(std::shared_ptr<const SubgoalTarget> target,
                               const RewardConfig& rewards, int max_actions)
    : target_(std::move(target)), rewards_(rewards), max_actions_(max_actions) {
  NMC_CHECK(target_ && max_actions_ >= 1);
}

void SubgoalEpisode::Reset(const sim::Pose& spawn) {
  NMC_CHECK(target_);
  pose_ = spawn;
  distance_ = target_->DistanceAt(spawn.x, spawn.z);
  actions_ = 0;
  done_ = false;
  success_ = false;
}

TaskStep SubgoalEpisode::Step(int action) {
  NMC_CHECK_MSG(!done_, "step after the episode ended");
  NMC_CHECK(action >= 0 && action < sim::kNumActions);
  TaskStep s;
  if (action == sim::kStop) {
    done_ = s.done = true;
    success_ = s.success = target_->Success(pose_);
    s.reward = success_ ? rewards_.success : 0.0;
    return s;
  }
  const sim::NavMap& nav = target_->nav();
  const sim::StepOutcome out = nav.Step(pose_, action);
  const double d = target_->DistanceAt(out.pose.x, out.pose.z);
  s.collided = out.collided;
  s.reward = ShapedReward(rewards_, nav.config().step_m, distance_, d, out.collided);
  pose_ = out.pose;
  distance_ = d;
  ++actions_;
  if (actions_ >= max_actions_) done_ = s.done = true;
  return s;
}

}  // namespace nmc::task
