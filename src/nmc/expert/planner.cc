#include "nmc/expert/planner.h"

#include <cmath>
#include <cstdint>
#include <deque>
#include <queue>
#include <algorithm>
#include <limits>
#include <tuple>

#include "nmc/core/check.h"

namespace nmc::expert {

const FieldTable<PlannerConfig>& PlannerConfigFields() {
  using C = PlannerConfig;
  static const FieldTable<C> t =
      FieldTable<C>("PlannerConfig", "planner setting")
          .Real("merge_cell_m", &C::merge_cell_m, Range::Closed(0.01, 0.5),
                "poses in one cell of this size (same heading) are one search state, m")
          .Int("max_expansions", &C::max_expansions, 1000, 1000000000,
               "give up after this many states")
          .Bool("eqa_box_check", &C::eqa_box_check,
                "EQA's expert graph: a forward move needs its whole bounding box free");
  return t;
}

namespace {

struct Node {
  sim::Pose pose;
  int parent;  // index into nodes, -1 for the start
  int action;  // action taken at the parent to get here
  int g;       // actions from the start
};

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

// Search states: poses merged by (grid cell of merge_cell_m, heading), so
// the best-g table is a dense array.
class StateIndex {
 public:
  StateIndex(const sim::NavMap& nav, double cell)
      : nav_(nav), cell_(cell), nh_(nav.config().num_headings) {
    const double w = nav.grid_nx() * nav.grid_cell_m();
    const double d = nav.grid_nz() * nav.grid_cell_m();
    nx_ = static_cast<int>(std::ceil(w / cell_)) + 1;
    nz_ = static_cast<int>(std::ceil(d / cell_)) + 1;
  }
  size_t size() const { return static_cast<size_t>(nx_) * nz_ * nh_; }
  size_t Of(const sim::Pose& p) const {
    const int i = std::clamp(static_cast<int>((p.x - nav_.grid_x0()) / cell_), 0, nx_ - 1);
    const int j = std::clamp(static_cast<int>((p.z - nav_.grid_z0()) / cell_), 0, nz_ - 1);
    return (static_cast<size_t>(j) * nx_ + i) * nh_ + p.heading;
  }

 private:
  const sim::NavMap& nav_;
  double cell_;
  int nh_, nx_ = 0, nz_ = 0;
};

thread_local int last_expansions = 0;

// Every grid cell of the bounding box of the move from a to b is free.
bool BoxFree(const sim::NavMap& nav, const sim::Pose& a, const sim::Pose& b) {
  int i0, j0, i1, j1;
  nav.CellOf(a.x, a.z, &i0, &j0);
  nav.CellOf(b.x, b.z, &i1, &j1);
  for (int j = std::min(j0, j1); j <= std::max(j0, j1); ++j)
    for (int i = std::min(i0, i1); i <= std::max(i0, i1); ++i)
      if (!nav.CellFree(i, j)) return false;
  return true;
}

// Search with priority g + h (h == 0 gives breadth-first order) to the
// first expanded pose where at_goal holds.
template <typename Heuristic, typename GoalTest>
bool Search(const sim::NavMap& nav, const sim::Pose& start, GoalTest at_goal,
            const PlannerConfig& cfg, Heuristic h, ExpertPath* path) {
  const StateIndex index(nav, cfg.merge_cell_m);
  // The best-g table is reused across searches on a thread: a stamp per
  // entry says whether it belongs to this search, so nothing is cleared.
  // Stamp and g share a 4-byte entry: one cache miss per lookup, and half
  // the memory of two int arrays.
  struct Entry {
    uint16_t stamp;
    uint16_t g;
  };
  thread_local std::vector<Entry> table;
  thread_local uint16_t stamp = 0;
  thread_local std::vector<Node> nodes;
  if (table.size() < index.size()) table.resize(index.size(), Entry{0, 0});
  if (++stamp == 0) {
    std::fill(table.begin(), table.end(), Entry{0, 0});
    stamp = 1;
  }
  const uint16_t now = stamp;
  constexpr int kMaxG = std::numeric_limits<uint16_t>::max();
  auto best = [&](size_t key) {
    return table[key].stamp == now ? static_cast<int>(table[key].g)
                                   : std::numeric_limits<int>::max();
  };
  auto set_best = [&](size_t key, int g) {
    table[key] = Entry{now, static_cast<uint16_t>(std::min(g, kMaxG))};
  };
  nodes.clear();
  // (f, -g, node): ties go to the deeper node.
  using Item = std::tuple<int, int, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  nodes.push_back({start, -1, -1, 0});
  set_best(index.Of(start), 0);
  open.push({h(start), 0, 0});
  int& expansions = last_expansions;
  expansions = 0;
  while (!open.empty()) {
    const auto [f, neg_g, idx] = open.top();
    open.pop();
    const Node node = nodes[idx];
    if (node.g > best(index.Of(node.pose))) continue;  // superseded
    if (at_goal(node.pose)) {
      Unwind(nodes, idx, path);
      return true;
    }
    if (++expansions > cfg.max_expansions) return false;
    for (int a = 0; a < 3; ++a) {
      const sim::StepOutcome o = nav.Step(node.pose, a);
      if (o.collided) continue;
      if (a == sim::kForward && cfg.eqa_box_check && !BoxFree(nav, node.pose, o.pose)) continue;
      const size_t key = index.Of(o.pose);
      const int g = node.g + 1;
      if (best(key) <= g || g >= kMaxG) continue;
      const int hv = h(o.pose);
      if (hv < 0) continue;  // unreachable
      set_best(key, g);
      nodes.push_back({o.pose, idx, a, g});
      open.push({g + hv, -g, static_cast<int>(nodes.size()) - 1});
    }
  }
  return false;
}

}  // namespace

int LastSearchExpansions() { return last_expansions; }

std::vector<int> GoalCells(const sim::NavMap& nav, const Goal& goal) {
  return nav.CellsNear({goal.x, goal.z, goal.x, goal.z}, goal.radius_m);
}

bool PlanPath(const sim::NavMap& nav, const sim::Pose& start, const Goal& goal,
              const PlannerConfig& cfg, ExpertPath* path,
              const sim::DistanceField* goal_field,
              const std::function<bool(const sim::Pose&)>& accept) {
  sim::DistanceField local;
  if (!goal_field) {
    local = nav.DistanceTo(GoalCells(nav, goal));
    goal_field = &local;
  }
  const double inv_step = 0.97 / nav.config().step_m;
  const int nh = nav.config().num_headings;
  auto h = [&](const sim::Pose& p) {
    const float d = nav.Lookup(*goal_field, p.x, p.z);
    if (!std::isfinite(d)) return -1;
    // Forward moves still needed; the grid distance is measured to the
    // goal region's cells, so subtract a cell for safety.
    const double fwd = std::max(0.0, (d - nav.grid_cell_m()) * inv_step);
    // Every turn changes the heading by one step, so at least the circular
    // heading distance to the goal heading is still to be turned.
    const int dh = std::abs(p.heading - goal.heading);
    const int turns = std::min(dh, nh - dh);
    return static_cast<int>(fwd) + turns;
  };
  return Search(
      nav, start,
      [&](const sim::Pose& p) { return AtGoal(p, goal) && (!accept || accept(p)); }, cfg, h, path);
}

bool PlanToRegion(const sim::NavMap& nav, const sim::Pose& start, const PlannerConfig& cfg,
                  const std::function<double(double, double)>& distance, double slack_m,
                  const std::function<bool(const sim::Pose&)>& is_goal, ExpertPath* path) {
  const double inv_step = 0.97 / nav.config().step_m;
  auto h = [&](const sim::Pose& p) {
    const double d = distance(p.x, p.z);
    if (!std::isfinite(d)) return -1;
    return static_cast<int>(std::max(0.0, (d - slack_m - nav.grid_cell_m()) * inv_step));
  };
  return Search(nav, start, is_goal, cfg, h, path);
}

bool BreadthFirstPath(const sim::NavMap& nav, const sim::Pose& start,
                      const Goal& goal, const PlannerConfig& cfg,
                      ExpertPath* path) {
  return Search(
      nav, start, [&](const sim::Pose& p) { return AtGoal(p, goal); }, cfg,
      [](const sim::Pose&) { return 0; }, path);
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
