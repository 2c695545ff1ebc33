// The sub-policy task as an environment (paper sec. 3.3, Table 2): an
// agent is asked to exit-room, find-room[type] or find-object[type] from a
// spawn, acts for at most 50 actions, and is rewarded for progress along a
// geodesic distance field to the subgoal's target, penalised for
// collisions, and paid 1 for stopping in a successful state.
//
// Training (train/rl.h) and evaluation (eval/executor.h) step agents
// through the same SubgoalEpisode, so "success" means one thing everywhere.
// LibTorch-free.
#ifndef NMC_TASK_SUBGOAL_TASK_H_
#define NMC_TASK_SUBGOAL_TASK_H_

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/core/rng.h"
#include "nmc/eqa/dataset.h"
#include "nmc/sim/nav.h"

namespace nmc::task {

// A sub-policy's action cap (paper sec. 4: 50 steps).
inline constexpr int kSubgoalMaxActions = 50;
// find-object succeeds within this distance of an instance (paper Table 2).
inline constexpr double kFindObjectSuccessM = 0.75;
// SubgoalTarget::DistanceAt where the field does not reach, metres.
inline constexpr double kUnreachedM = 1000.0;
// exit-room's shaping target: free cells of the room beyond the door within
// this distance of the doorway ("just outside the room").
inline constexpr double kDoorZoneM = 0.5;

// The rewards of the navigation tasks. The shaped term is
// progress_per_step * (d_before - d_after) / step_m, so one forward step of
// geodesic progress earns progress_per_step (in the field's metres: on
// find-object's and EQA's connMap an axis-aligned step counts 0.79 of that,
// a diagonal one 1.09).
struct RewardConfig {
  double success = 1.0;             // terminal reward on success (paper: 1)
  double progress_per_step = 0.02;  // shaped reward for one step_m of progress (ours)
  double collision = 0.02;          // subtracted per blocked forward move (paper: 0.02)
};
const FieldTable<RewardConfig>& RewardConfigFields();
Json RewardConfigToJson(const RewardConfig& c);
// Missing fields keep their defaults; unknown or negative ones are errors.
RewardConfig RewardConfigFromJson(const JsonReader& r);

// What a sub-policy is asked to do, where.
struct SubgoalGoal {
  int subgoal = 0;      // expert::kExitRoomId, FindRoomId(..) or FindObjectId(..)
  int start_room = -1;  // the room the sub-policy is called in
  // exit-room: the room beyond the door the expert used and that door;
  // -1: any room through any door of start_room.
  int exit_room = -1;
  int exit_door = -1;
  // find-object: the instance the shaping measures to (the question's
  // target); -1: every instance of the type in start_room. Success accepts
  // any instance of the type in the agent's room either way.
  int object = -1;
  bool operator<(const SubgoalGoal& o) const {
    return std::tie(subgoal, start_room, exit_room, exit_door, object) <
           std::tie(o.subgoal, o.start_room, o.exit_room, o.exit_door, o.object);
  }
};

// The goal of plan step `step` of `record` (start room from the step's
// first pose; exit-room's door and room from where the expert crossed).
SubgoalGoal GoalOfPlanStep(const sim::House& house, const eqa::QuestionRecord& record,
                           const expert::PlanStep& step);

// The target of a goal in one house: the distance field the shaped reward
// measures and the success test. exit-room and find-room use the
// 16-connected geodesic field (NavMap::DistanceTo) to the target cells
// (exit-room: the far room's free cells within kDoorZoneM of the door;
// find-room: every free cell of every room of the type other than the
// start room); find-object uses EQA's connMap to the object's region, as
// the dataset's d0. Immutable; shared across threads.
class SubgoalTarget {
 public:
  // Throws InputError if the goal has no reachable target in this house
  // (e.g. find-room of a type the house lacks).
  SubgoalTarget(const sim::NavMap& nav, const SubgoalGoal& goal);
  const SubgoalGoal& goal() const { return goal_; }
  const sim::NavMap& nav() const { return *nav_; }
  // Metres to the target from (x, z); a large finite value (1000 m) where
  // the field does not reach, so that rewards stay finite.
  double DistanceAt(double x, double z) const;
  // True iff stopping at `pose` succeeds (paper Table 2, as the issue
  // defines it): exit-room in exit_room (any room other than start_room if
  // -1); find-room in a room of the type other than start_room; find-object
  // within kFindObjectSuccessM of an instance of the type that stands in
  // the agent's own room.
  bool Success(const sim::Pose& pose) const;

 private:
  const sim::NavMap* nav_;
  SubgoalGoal goal_;
  sim::DistanceField field_;
};

// Thread-safe cache of SubgoalTargets per (house, goal): a field costs about
// 10 ms to build and RL resets thousands of episodes on the same goals.
// Cleared before an insertion that would exceed `max_entries`.
class TargetCache {
 public:
  explicit TargetCache(size_t max_entries = 4096) : max_entries_(max_entries) {}
  std::shared_ptr<const SubgoalTarget> Get(const sim::NavMap& nav, const SubgoalGoal& goal);
  size_t size() const;

 private:
  size_t max_entries_;
  mutable std::mutex mu_;
  std::map<std::pair<const sim::NavMap*, SubgoalGoal>, std::shared_ptr<const SubgoalTarget>>
      cache_;
};

// What one action did to an episode.
struct TaskStep {
  double reward = 0;      // shaped + collision + terminal
  bool collided = false;
  bool done = false;      // stopped, or the action cap reached
  bool success = false;   // only when done
};

// One sub-policy episode: reset at a spawn, step actions (stop included).
// The cap counts movement actions: after `max_actions` of them the episode
// ends unsuccessfully (a stop is still allowed before that).
class SubgoalEpisode {
 public:
  SubgoalEpisode() = default;
  SubgoalEpisode(std::shared_ptr<const SubgoalTarget> target, const RewardConfig& rewards,
                 int max_actions = kSubgoalMaxActions);
  void Reset(const sim::Pose& spawn);
  // Requires !done(). Returns the action's reward and what it did.
  TaskStep Step(int action);
  const sim::Pose& pose() const { return pose_; }
  bool done() const { return done_; }
  bool success() const { return success_; }
  int actions() const { return actions_; }
  double distance() const { return distance_; }  // metres to the target now
  const SubgoalTarget& target() const { return *target_; }

 private:
  std::shared_ptr<const SubgoalTarget> target_;
  RewardConfig rewards_;
  int max_actions_ = kSubgoalMaxActions;
  sim::Pose pose_;
  double distance_ = 0;
  int actions_ = 0;
  bool done_ = true, success_ = false;
};

// An ideal sub-policy's action at `pose`: stop where stopping succeeds;
// otherwise go forward if that is the heading whose forward move lowers
// the target distance most, else turn toward that heading (the shorter
// way); stop where no forward move lowers it (stuck). A greedy descent of
// the target's field, for tests and for running a master on perfect
// sub-policies.
int IdealAction(const SubgoalTarget& target, const sim::Pose& pose);

// The relabelling expert of DAgger (train/dagger.h) at `pose`: stop
// exactly where stopping succeeds; otherwise the first action of the
// cheapest "turn to heading h, then one forward move" over the headings
// whose forward move is free and descends the target's field, costed as
// the actions A* counts: turns + 1 + (target distance after the move) /
// step_m for the forward moves still to come. Ties go to the nearest
// heading, the current one first. Unlike IdealAction it turns only where
// turning saves a forward move, as the planner's shortest paths do, and
// never stops outside the success region: where no move descends it turns
// toward the nearest free heading (where every move is blocked, left).
int LookaheadAction(const SubgoalTarget& target, const sim::Pose& pose);

// A uniformly drawn free pose (cell centre, random heading) in room
// `room`. Requires the room to have a free cell.
sim::Pose RandomPoseInRoom(const sim::NavMap& nav, int room, Rng* rng);

// The reward of one navigation action from the distances before and after
// it (metres), as every task here computes it.
double ShapedReward(const RewardConfig& rewards, double step_m, double d_before,
                    double d_after, bool collided);

}  // namespace nmc::task

#endif  // NMC_TASK_SUBGOAL_TASK_H_
