#include "apps/nmc/tour.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"

namespace nmc::app {

sim::Pose TourStart(const sim::NavMap& nav) {
  const sim::House& h = nav.house();
  int best = 0;
  for (size_t r = 1; r < h.rooms.size(); ++r)
    if (h.rooms[r].cell.Area() > h.rooms[best].cell.Area()) best = static_cast<int>(r);
  const std::vector<int> cells = nav.CellsInRoom(best);
  NMC_CHECK_MSG(!cells.empty(), "largest room has no free cell");
  const double cx = h.rooms[best].cell.CenterX(), cz = h.rooms[best].cell.CenterZ();
  double best_d = 1e30;
  sim::Pose p;
  for (int c : cells) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    const double d = std::hypot(x - cx, z - cz);
    if (d < best_d) {
      best_d = d;
      p.x = x;
      p.z = z;
    }
  }
  return p;
}

std::vector<TourStep> PlanTour(const sim::NavMap& nav, const sim::Pose& start,
                               int max_steps) {
  const sim::House& h = nav.house();
  const int n = static_cast<int>(h.rooms.size());
  const int nh = nav.config().num_headings;
  std::vector<TourStep> steps{{start, -1, -1}};
  std::vector<bool> visited(n, false);
  sim::Pose pose = start;
  const int here = h.RoomAt(pose.x, pose.z);
  if (here >= 0) visited[here] = true;
  // One distance field per room (to a small zone at its centre), computed
  // once: the fields do not depend on where the agent is.
  std::vector<sim::DistanceField> fields(n);
  for (int r = 0; r < n; ++r) {
    const sim::Rect& c = h.rooms[r].cell;
    std::vector<int> goal = nav.CellsNear(
        {c.CenterX() - 0.3, c.CenterZ() - 0.3, c.CenterX() + 0.3, c.CenterZ() + 0.3}, 0.6);
    if (goal.empty()) goal = nav.CellsInRoom(r);
    if (!goal.empty()) fields[r] = nav.DistanceTo(goal);
  }
  while (static_cast<int>(steps.size()) <= max_steps) {
    // Nearest unvisited room (by geodesic distance from here).
    int target = -1;
    float best = sim::DistanceField::kUnreachable;
    for (int r = 0; r < n; ++r) {
      if (visited[r] || fields[r].metres.empty()) continue;
      const float d = nav.Lookup(fields[r], pose.x, pose.z);
      if (d < best) {
        best = d;
        target = r;
      }
    }
    if (target < 0) break;
    visited[target] = true;
    const sim::DistanceField& field = fields[target];
    // Walk until close to the goal region or stuck.
    int stuck = 0;
    while (static_cast<int>(steps.size()) <= max_steps) {
      const float d_here = nav.Lookup(field, pose.x, pose.z);
      if (d_here < 0.4f) break;
      int best_h = pose.heading;
      float best_d = d_here;
      for (int hh = 0; hh < nh; ++hh) {
        const sim::StepOutcome o = nav.Step({pose.x, pose.z, hh}, sim::kForward);
        if (o.collided) continue;
        const float d = nav.Lookup(field, o.pose.x, o.pose.z);
        if (d < best_d - 1e-4f) {
          best_d = d;
          best_h = hh;
        }
      }
      if (best_d >= d_here) {
        if (++stuck > 3) break;
      }
      int action;
      if (best_h == pose.heading) {
        action = sim::kForward;
      } else {
        const int diff = (best_h - pose.heading + nh) % nh;
        action = diff <= nh / 2 ? sim::kTurnRight : sim::kTurnLeft;
      }
      pose = nav.Step(pose, action).pose;
      steps.push_back({pose, action, target});
      const int room = h.RoomAt(pose.x, pose.z);
      if (room >= 0) visited[room] = true;
    }
  }
  return steps;
}

}  // namespace nmc::app
