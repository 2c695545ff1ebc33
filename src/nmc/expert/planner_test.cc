#include "nmc/expert/planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "nmc/sim/generator.h"
#include "nmc/sim/nav.h"
#include "nmc/sim/test_houses.h"

namespace nmc::expert {
namespace {

using sim::House;
using sim::NavMap;
using sim::Pose;

constexpr int kEast = 0;
constexpr int kSouth = 10;
constexpr int kWest = 20;
constexpr int kNorth = 30;

Goal MakeGoal(double x, double z, int heading, double radius = 0.3) {
  Goal g;
  g.x = x;
  g.z = z;
  g.heading = heading;
  g.radius_m = radius;
  return g;
}

// The invariants of every expert path from `start` to `goal`.
void ExpectValidPath(const NavMap& nav, const Pose& start, const Goal& goal,
                     const ExpertPath& p, const std::string& what) {
  ASSERT_FALSE(p.actions.empty()) << what;
  ASSERT_EQ(p.poses.size(), p.actions.size()) << what;
  EXPECT_EQ(p.poses.front(), start) << what;
  EXPECT_EQ(p.actions.back(), sim::kStop) << what;
  for (size_t i = 0; i + 1 < p.actions.size(); ++i)
    EXPECT_NE(p.actions[i], sim::kStop) << what << " action " << i;
  const Pose& last = p.poses.back();
  EXPECT_LE(std::hypot(last.x - goal.x, last.z - goal.z), goal.radius_m + 1e-9)
      << what;
  EXPECT_EQ(last.heading, goal.heading) << what;
  EXPECT_TRUE(ReplayMatches(nav, p)) << what;
  for (const Pose& q : p.poses) EXPECT_TRUE(nav.IsFree(q.x, q.z)) << what;
}

struct Case {
  Pose start;
  Goal goal;
};

// A* and breadth-first search agree on the number of actions, and both
// paths are valid.
void ExpectAStarMatchesBfs(const House& h, const std::vector<Case>& cases,
                           const PlannerConfig& cfg = {}) {
  const NavMap nav(h, sim::AgentConfig{});
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const std::string what = h.name + " case " + std::to_string(k);
    ASSERT_TRUE(nav.IsFree(c.start.x, c.start.z)) << what;
    ExpertPath astar, bfs;
    ASSERT_TRUE(PlanPath(nav, c.start, c.goal, cfg, &astar)) << what;
    ASSERT_TRUE(BreadthFirstPath(nav, c.start, c.goal, cfg, &bfs)) << what;
    ExpectValidPath(nav, c.start, c.goal, astar, what + " A*");
    ExpectValidPath(nav, c.start, c.goal, bfs, what + " BFS");
    EXPECT_EQ(astar.size(), bfs.size()) << what;
    // A precomputed goal field gives the same path.
    const sim::DistanceField field = nav.DistanceTo(GoalCells(nav, c.goal));
    ExpertPath with_field;
    ASSERT_TRUE(PlanPath(nav, c.start, c.goal, cfg, &with_field, &field)) << what;
    EXPECT_EQ(with_field.actions, astar.actions) << what;
  }
}

TEST(PlannerTest, StraightRunHasTheKnownLength) {
  const House h = sim::testing::OneRoom();
  const NavMap nav(h, sim::AgentConfig{});
  // 2 m east: four forward moves, then stop.
  const Pose start{1.0, 1.5, kEast};
  const Goal goal = MakeGoal(3.0, 1.5, kEast);
  ExpertPath p;
  ASSERT_TRUE(PlanPath(nav, start, goal, PlannerConfig{}, &p));
  EXPECT_EQ(p.actions, (std::vector<int>{0, 0, 0, 0, 3}));
  EXPECT_NEAR(p.poses.back().x, 3.0, 1e-9);
  // Already at the goal: just stop.
  ASSERT_TRUE(PlanPath(nav, Pose{3.1, 1.5, kEast}, goal, PlannerConfig{}, &p));
  EXPECT_EQ(p.actions, (std::vector<int>{3}));
  // Same place, goal heading a quarter turn to the right: ten right turns.
  ASSERT_TRUE(PlanPath(nav, Pose{3.0, 1.5, kEast}, MakeGoal(3.0, 1.5, kSouth),
                       PlannerConfig{}, &p));
  EXPECT_EQ(p.actions, (std::vector<int>{2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 3}));
  // ... and a quarter turn to the left: ten left turns (wrapping 0 -> 39).
  ASSERT_TRUE(PlanPath(nav, Pose{3.0, 1.5, kEast}, MakeGoal(3.0, 1.5, kNorth),
                       PlannerConfig{}, &p));
  EXPECT_EQ(p.actions, (std::vector<int>{1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 3}));
}

TEST(PlannerTest, AStarMatchesBreadthFirstInOneRoom) {
  ExpectAStarMatchesBfs(
      sim::testing::OneRoom(),
      {{{1.0, 1.5, kEast}, MakeGoal(3.0, 1.5, kEast)},
       {{1.0, 1.5, kEast}, MakeGoal(3.0, 2.2, kWest)},
       {{0.5, 0.5, kSouth}, MakeGoal(3.4, 2.4, kNorth)},
       {{3.5, 2.5, 7}, MakeGoal(0.6, 0.8, 33)},
       {{2.0, 1.5, kNorth}, MakeGoal(2.0, 1.5, kSouth)}});
}

TEST(PlannerTest, AStarMatchesBreadthFirstInACorridor) {
  ExpectAStarMatchesBfs(
      sim::testing::Corridor(),
      {{{0.5, 0.6, kEast}, MakeGoal(7.0, 0.6, kEast)},
       {{0.5, 0.6, kWest}, MakeGoal(6.0, 0.4, kEast)},
       {{7.5, 0.8, kSouth}, MakeGoal(1.0, 0.6, kWest)}});
}

TEST(PlannerTest, AStarMatchesBreadthFirstThroughADoor) {
  ExpectAStarMatchesBfs(
      sim::testing::TwoRooms(),
      {{{1.0, 1.5, kEast}, MakeGoal(7.0, 1.5, kEast)},
       {{1.0, 0.5, kNorth}, MakeGoal(6.5, 2.5, kSouth)},
       {{7.5, 2.6, kWest}, MakeGoal(0.8, 0.6, 25)}});
  // The path really goes through the doorway (x = 4, z in [1, 2]).
  const House h = sim::testing::TwoRooms();
  const NavMap nav(h, sim::AgentConfig{});
  ExpertPath p;
  ASSERT_TRUE(PlanPath(nav, {1.0, 0.5, kNorth}, MakeGoal(6.5, 2.5, kSouth),
                       PlannerConfig{}, &p));
  bool west = true;
  for (const Pose& q : p.poses) {
    if (west && q.x > 4.0) west = false;
    if (std::abs(q.x - 4.0) < 0.075) {
      EXPECT_TRUE(q.z > 1.0 && q.z < 2.0) << q.z;
    }
  }
  EXPECT_FALSE(west);
}

TEST(PlannerTest, ReplayDetectsACorruptedAction) {
  const House h = sim::testing::TwoRooms();
  const NavMap nav(h, sim::AgentConfig{});
  ExpertPath p;
  ASSERT_TRUE(PlanPath(nav, {1.0, 1.5, kEast}, MakeGoal(7.0, 1.5, kEast),
                       PlannerConfig{}, &p));
  ASSERT_TRUE(ReplayMatches(nav, p));
  ASSERT_GE(p.size(), 4);
  for (int i : {0, p.size() / 2, p.size() - 2}) {
    ExpertPath bad = p;
    bad.actions[i] = bad.actions[i] == sim::kForward ? sim::kTurnLeft : sim::kForward;
    EXPECT_FALSE(ReplayMatches(nav, bad)) << i;
  }
  // A moved pose, a missing final stop, a short action list, an empty path.
  ExpertPath moved = p;
  moved.poses[p.size() / 2].x += 0.01;
  EXPECT_FALSE(ReplayMatches(nav, moved));
  ExpertPath no_stop = p;
  no_stop.actions.back() = sim::kForward;
  EXPECT_FALSE(ReplayMatches(nav, no_stop));
  ExpertPath short_actions = p;
  short_actions.actions.pop_back();
  EXPECT_FALSE(ReplayMatches(nav, short_actions));
  EXPECT_FALSE(ReplayMatches(nav, ExpertPath{}));
}

TEST(PlannerTest, UnreachableGoalFails) {
  const House h = sim::testing::TwoRoomsNoDoor();
  const NavMap nav(h, sim::AgentConfig{});
  const Pose start{1.0, 1.5, kEast};
  const Goal goal = MakeGoal(6.0, 1.5, kEast);
  EXPECT_FALSE(GoalCells(nav, goal).empty());
  ExpertPath p;
  EXPECT_FALSE(PlanPath(nav, start, goal, PlannerConfig{}, &p));
  EXPECT_FALSE(BreadthFirstPath(nav, start, goal, PlannerConfig{}, &p));
  // Reachable in the same house: the goal in the start's own room.
  EXPECT_TRUE(PlanPath(nav, start, MakeGoal(3.0, 1.5, kEast), PlannerConfig{}, &p));
}

TEST(PlannerTest, GivesUpAfterMaxExpansions) {
  const House h = sim::testing::TwoRooms();
  const NavMap nav(h, sim::AgentConfig{});
  PlannerConfig cfg;
  cfg.max_expansions = 5;
  ExpertPath p;
  EXPECT_FALSE(PlanPath(nav, {1.0, 1.5, kWest}, MakeGoal(7.0, 1.5, kEast), cfg, &p));
  EXPECT_FALSE(BreadthFirstPath(nav, {1.0, 1.5, kWest}, MakeGoal(7.0, 1.5, kEast), cfg, &p));
}

TEST(PlannerTest, GoalCellsLieWithinTheRadius) {
  const House h = sim::testing::OneRoom();
  const NavMap nav(h, sim::AgentConfig{});
  const Goal goal = MakeGoal(2.0, 1.5, kEast, 0.3);
  const std::vector<int> cells = GoalCells(nav, goal);
  // A disc of radius 0.3 m holds about pi * 0.09 / 0.0025 = 113 cells.
  EXPECT_GT(cells.size(), 90u);
  EXPECT_LT(cells.size(), 140u);
  for (int c : cells) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    EXPECT_LE(std::hypot(x - goal.x, z - goal.z), goal.radius_m + nav.grid_cell_m());
  }
}

// The free cell of `nav` nearest to (x, z).
void NearestFree(const NavMap& nav, double x, double z, double* fx, double* fz) {
  double best = 1e18;
  for (int j = 0; j < nav.grid_nz(); ++j)
    for (int i = 0; i < nav.grid_nx(); ++i) {
      if (!nav.CellFree(i, j)) continue;
      double cx, cz;
      nav.CellCenter(i, j, &cx, &cz);
      const double d = std::hypot(cx - x, cz - z);
      if (d < best) {
        best = d;
        *fx = cx;
        *fz = cz;
      }
    }
}

TEST(PlannerTest, AStarMatchesBreadthFirstInAGeneratedHouse) {
  const House h = sim::GenerateHouse(3);
  const NavMap nav(h, sim::AgentConfig{});
  const sim::Rect in = h.Interior(0);
  Pose start;
  NearestFree(nav, in.CenterX(), in.CenterZ(), &start.x, &start.z);
  start.heading = 5;
  ASSERT_TRUE(nav.IsFree(start.x, start.z));
  int si, sj;
  nav.CellOf(start.x, start.z, &si, &sj);
  const sim::DistanceField field = nav.DistanceTo({nav.Index(si, sj)});
  // Goals whose geodesic distance from the start is nearest 4 m and 2.5 m.
  for (double want : {4.0, 2.5}) {
    int best = -1;
    for (int c = 0; c < static_cast<int>(field.metres.size()); ++c)
      if (std::isfinite(field.metres[c]) &&
          (best < 0 || std::abs(field.metres[c] - want) < std::abs(field.metres[best] - want)))
        best = c;
    ASSERT_GE(best, 0);
    ASSERT_NEAR(field.metres[best], want, 0.2);
    Goal goal;
    nav.CellCenter(best % nav.grid_nx(), best / nav.grid_nx(), &goal.x, &goal.z);
    goal.heading = 27;
    ExpertPath astar, bfs;
    ASSERT_TRUE(PlanPath(nav, start, goal, PlannerConfig{}, &astar)) << want;
    ASSERT_TRUE(BreadthFirstPath(nav, start, goal, PlannerConfig{}, &bfs)) << want;
    ExpectValidPath(nav, start, goal, astar, "generated A*");
    ExpectValidPath(nav, start, goal, bfs, "generated BFS");
    EXPECT_EQ(astar.size(), bfs.size()) << want;
    // At least the forward moves the geodesic distance needs.
    int forward = 0;
    for (int a : astar.actions) forward += a == sim::kForward;
    EXPECT_GE(forward, static_cast<int>((want - 0.2 - goal.radius_m) / 0.5 * 0.97));
  }
}

// How many forward moves of p have a blocked grid cell in their bounding box.
int MovesWithABlockedBox(const NavMap& nav, const ExpertPath& p) {
  int blocked = 0;
  for (size_t k = 0; k + 1 < p.poses.size(); ++k) {
    if (p.actions[k] != sim::kForward) continue;
    int i0, j0, i1, j1;
    nav.CellOf(p.poses[k].x, p.poses[k].z, &i0, &j0);
    nav.CellOf(p.poses[k + 1].x, p.poses[k + 1].z, &i1, &j1);
    bool free = true;
    for (int j = std::min(j0, j1); j <= std::max(j0, j1); ++j)
      for (int i = std::min(i0, i1); i <= std::max(i0, i1); ++i) free &= nav.CellFree(i, j);
    blocked += !free;
  }
  return blocked;
}

TEST(PlannerTest, EqaBoxCheckRulesOutMovesWhoseBoxIsBlocked) {
  PlannerConfig box;
  box.eqa_box_check = true;
  // Still the fewest actions over its own move set.
  ExpectAStarMatchesBfs(sim::testing::TwoRooms(),
                        {{{1.0, 0.5, kNorth}, MakeGoal(6.5, 2.5, kSouth)},
                         {{7.5, 2.6, kWest}, MakeGoal(0.8, 0.6, 25)}},
                        box);
  // Through the door of a generated house: the plain path cuts a corner
  // somewhere; the box-checked one never does and is no shorter.
  const House h = sim::GenerateHouse(3);
  const NavMap nav(h, sim::AgentConfig{});
  int plain_blocked = 0;
  for (int room = 1; room < static_cast<int>(h.rooms.size()); ++room) {
    Pose start;
    NearestFree(nav, h.Interior(0).CenterX(), h.Interior(0).CenterZ(), &start.x, &start.z);
    start.heading = 5;
    Goal goal;
    NearestFree(nav, h.Interior(room).CenterX(), h.Interior(room).CenterZ(), &goal.x, &goal.z);
    goal.heading = 27;
    goal.radius_m = 0.3;
    ExpertPath plain, checked;
    ASSERT_TRUE(PlanPath(nav, start, goal, PlannerConfig{}, &plain)) << room;
    ASSERT_TRUE(PlanPath(nav, start, goal, box, &checked)) << room;
    ExpectValidPath(nav, start, goal, checked, "box-checked to room " + std::to_string(room));
    EXPECT_EQ(MovesWithABlockedBox(nav, checked), 0) << room;
    EXPECT_GE(checked.size(), plain.size()) << room;
    plain_blocked += MovesWithABlockedBox(nav, plain);
  }
  EXPECT_GT(plain_blocked, 0);
}

}  // namespace
}  // namespace nmc::expert
