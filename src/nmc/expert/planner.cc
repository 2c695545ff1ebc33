#include "nmc/expert/planner.h"

#include <cmath>
#include <deque>
#include <queue>
#include <unordered_map>

#include "nmc/core/check.h"

namespace nmc::expert {

namespace {

struct Node {
  sim::Pose pose;
  int parent;  // index into nodes, -1 for the start
  int action;  // action taken at the parent to get here
  int g;       // actions from the start
};

int64_t StateKey(const sim::Pose& p, double cell) {
  const int64_t i = std::llround(p.x / cell) + (1 << 20);
  const int64_t j = std::llround(p.z / cell) + (1 << 20);
  return ((i << 21) ^ j) * 512 + p.heading;
}

bool AtGoal(const sim::Pose& p, const Goal& g) {
  return p.heading == g.heading &&
         (p.x - g.x) * (p.x - g.x) + (p.z - g.z) * (p.z - g.z) <=
             g.radius_m * g.radius_m;
}

void Unwind(const std::vector<Node>& nodes, int last, ExpertPath* path) {
  std::vector<int> chain;
  for (int n = last; n >= 0; n = nodes[n].parent) chain.push_back(n);
  path->poses.clear();
  path->actions.clear();
  for (size_t k = chain.size(); k-- > 0;) {
    path->poses.push_back(nodes[chain[k]].pose);
    if (k > 0) path->actions.push_back(nodes[chain[k - 1]].action);
  }
  path->actions.push_back(sim::kStop);
}

// Search with priority g + h (h == 0 gives breadth-first order).
template <typename Heuristic>
bool Search(const sim::NavMap& nav, const sim::Pose& start, const Goal& goal,
            const PlannerConfig& cfg, Heuristic h, ExpertPath* path) {
  std::vector<Node> nodes;
  std::unordered_map<int64_t, int> best_g;
  // (f, -g, node): ties go to the deeper node.
  using Item = std::tuple<int, int, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  nodes.push_back({start, -1, -1, 0});
  best_g[StateKey(start, cfg.merge_cell_m)] = 0;
  open.push({h(start), 0, 0});
  int expansions = 0;
  while (!open.empty()) {
    const auto [f, neg_g, idx] = open.top();
    open.pop();
    const Node node = nodes[idx];
    if (-neg_g > node.g) continue;
    if (AtGoal(node.pose, goal)) {
      Unwind(nodes, idx, path);
      return true;
    }
    if (++expansions > cfg.max_expansions) return false;
    for (int a = 0; a < 3; ++a) {
      const sim::StepOutcome o = nav.Step(node.pose, a);
      if (o.collided) continue;
      const int64_t key = StateKey(o.pose, cfg.merge_cell_m);
      const int g = node.g + 1;
      auto it = best_g.find(key);
      if (it != best_g.end() && it->second <= g) continue;
      best_g[key] = g;
      const int hv = h(o.pose);
      if (hv < 0) continue;  // unreachable
      nodes.push_back({o.pose, idx, a, g});
      open.push({g + hv, -g, static_cast<int>(nodes.size()) - 1});
    }
  }
  return false;
}

}  // namespace

std::vector<int> GoalCells(const sim::NavMap& nav, const Goal& goal) {
  return nav.CellsNear({goal.x, goal.z, goal.x, goal.z}, goal.radius_m);
}

bool PlanPath(const sim::NavMap& nav, const sim::Pose& start, const Goal& goal,
              const PlannerConfig& cfg, ExpertPath* path,
              const sim::DistanceField* goal_field) {
  sim::DistanceField local;
  if (!goal_field) {
    local = nav.DistanceTo(GoalCells(nav, goal));
    goal_field = &local;
  }
  const double inv_step = 0.97 / nav.config().step_m;
  auto h = [&](const sim::Pose& p) {
    const float d = nav.Lookup(*goal_field, p.x, p.z);
    if (!std::isfinite(d)) return -1;
    // Forward moves still needed; the grid distance is measured to the
    // goal region's cells, so subtract a cell for safety.
    const double fwd = std::max(0.0, (d - nav.grid_cell_m()) * inv_step);
    return static_cast<int>(fwd);
  };
  return Search(nav, start, goal, cfg, h, path);
}

bool BreadthFirstPath(const sim::NavMap& nav, const sim::Pose& start,
                      const Goal& goal, const PlannerConfig& cfg,
                      ExpertPath* path) {
  return Search(nav, start, goal, cfg, [](const sim::Pose&) { return 0; }, path);
}

bool ReplayMatches(const sim::NavMap& nav, const ExpertPath& path) {
  if (path.poses.empty() || path.poses.size() != path.actions.size()) return false;
  sim::Pose p = path.poses[0];
  for (size_t i = 0; i + 1 < path.actions.size(); ++i) {
    const sim::StepOutcome o = nav.Step(p, path.actions[i]);
    if (o.collided) return false;
    p = o.pose;
    if (!(p == path.poses[i + 1])) return false;
  }
  return path.actions.back() == sim::kStop;
}

}  // namespace nmc::expert
