// Shortest action sequences between poses with the simulator's own
// dynamics: A* over (x, z, heading), and an exhaustive breadth-first search
// to check it against.
#ifndef NMC_EXPERT_PLANNER_H_
#define NMC_EXPERT_PLANNER_H_

#include <functional>
#include <vector>

#include "nmc/core/settings.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/nav.h"

namespace nmc::expert {

// An expert path: action i is taken at poses[i]; the last action is stop,
// and poses[i + 1] == NavMap::Step(poses[i], actions[i]).pose for every
// earlier i, so replaying the actions from poses[0] reproduces the path
// pose for pose.
struct ExpertPath {
  std::vector<sim::Pose> poses;
  std::vector<int> actions;
  int size() const { return static_cast<int>(actions.size()); }
};

// The goal of a search: any pose within radius_m of (x, z) whose heading is
// `heading`.
struct Goal {
  double x = 0, z = 0;
  int heading = 0;
  double radius_m = 0.3;
};

struct PlannerConfig {
  double merge_cell_m = 0.075;    // poses in one cell of this size (same
                                  //   heading) count as one search state;
                                  //   against 0.05 m: 2.3x fewer expansions,
                                  //   paths 0.1% longer on average
  int max_expansions = 4000000;   // give up after this many states
  // EQA's expert graph: a forward move is an edge only if every grid cell
  // of its bounding box is free (so moves across corners and close to
  // walls are ruled out and paths turn more). Off: moves follow the
  // simulator's collision check alone. On a 30-house build it lengthened
  // the median path from 84 to 87 actions and lowered d0 by 3-4%.
  bool eqa_box_check = false;
};

const FieldTable<PlannerConfig>& PlannerConfigFields();

// A* from `start` to `goal`. The heuristic is the grid geodesic distance to
// the goal region divided by the step length (scaled by 0.97 to stay below
// the true number of forward moves), so the path has the fewest actions up
// to the merging of nearby states. Returns false if no path is found.
// `goal_field`, if given, must be NavMap::DistanceTo of GoalCells(goal).
// `accept`, if given, must also hold at the final pose (e.g. "the object is
// in view"); goal poses it rejects are searched past.
bool PlanPath(const sim::NavMap& nav, const sim::Pose& start, const Goal& goal,
              const PlannerConfig& config, ExpertPath* path,
              const sim::DistanceField* goal_field = nullptr,
              const std::function<bool(const sim::Pose&)>& accept = nullptr);

// A* from `start` to the first pose where `is_goal` holds (a region, such
// as a sub-policy's success test), the fewest actions up to the merging of
// nearby states. The heuristic is (distance(x, z) - slack_m - one grid
// cell) / step_m, scaled by 0.97 and never negative: `distance` (metres;
// infinite where the goal cannot be reached, and those poses are not
// searched) must be within slack_m of 0 wherever is_goal can hold, or the
// path may be longer than the shortest.
bool PlanToRegion(const sim::NavMap& nav, const sim::Pose& start, const PlannerConfig& config,
                  const std::function<double(double, double)>& distance, double slack_m,
                  const std::function<bool(const sim::Pose&)>& is_goal, ExpertPath* path);

// States the last PlanPath or BreadthFirstPath on this thread expanded.
int LastSearchExpansions();

// Exhaustive breadth-first search over the same state space (for tests):
// the fewest actions, no heuristic.
bool BreadthFirstPath(const sim::NavMap& nav, const sim::Pose& start,
                      const Goal& goal, const PlannerConfig& config,
                      ExpertPath* path);

// Free grid cells within the goal radius.
std::vector<int> GoalCells(const sim::NavMap& nav, const Goal& goal);

// Replays `path.actions` from `path.poses[0]`; returns true iff every pose
// matches exactly.
bool ReplayMatches(const sim::NavMap& nav, const ExpertPath& path);

}  // namespace nmc::expert

#endif  // NMC_EXPERT_PLANNER_H_
