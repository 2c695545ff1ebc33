#include "nmc/sim/nav.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <cmath>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/test_houses.h"

namespace nmc::sim {
namespace {

using testing::Corridor;
using testing::LShape;
using testing::MakeObject;
using testing::OneRoom;
using testing::TwoRooms;
using testing::TwoRoomsNoDoor;

constexpr int kWhite = 13;  // colour index of "white" (types.h order)
constexpr int kEast = 0;    // heading 0 looks along +x
constexpr int kSouth = 10;  // heading 10 (90 degrees) looks along +z
constexpr int kWest = 20;

// Grid index of the cell that holds (x, z).
int CellAt(const NavMap& nav, double x, double z) {
  int i, j;
  nav.CellOf(x, z, &i, &j);
  return nav.Index(i, j);
}

// A refrigerator (its front facing west, quarter turn 1) whose footprint is
// x in [x - 0.35, x + 0.35], z in [z - 0.4, z + 0.4].
Object Fridge(int room, double x, double z) {
  return MakeObject("refrigerator", room, x, z, /*quarter_turns=*/1,
                    /*width_m=*/0.8, /*height_m=*/1.8, /*depth_m=*/0.7, kWhite);
}

TEST(NavTest, FixturesAreValidHouses) {
  for (const House& h : {OneRoom(), TwoRooms(), Corridor(), LShape(), testing::OneBalcony()})
    EXPECT_NO_THROW(ValidateHouse(h, h.name)) << h.name;
  // Built for unreachable-goal tests; as a house file it is refused (every
  // room must be reachable through doors).
  EXPECT_THROW(ValidateHouse(TwoRoomsNoDoor(), "no_door"), InputError);
}

// Found through the Python module: a huge or infinite coordinate overflowed
// the bucket index (a crash); such points are simply not free.
TEST(NavTest, HugeAndNonFiniteCoordinatesAreNotFree) {
  const House h = TwoRooms();
  const NavMap nav(h, AgentConfig{});
  const double inf = std::numeric_limits<double>::infinity();
  for (double x : {1e10, -1e10, 3e9, inf, -inf, std::nan("")})
    for (double z : {1.5, 1e10, inf}) EXPECT_FALSE(nav.IsFree(x, z)) << x << ", " << z;
  int i = -1, j = -1;
  nav.CellOf(1e300, -inf, &i, &j);
  EXPECT_EQ(i, nav.grid_nx() - 1);
  EXPECT_EQ(j, 0);
  EXPECT_TRUE(nav.IsFree(2.0, 1.5));
}

TEST(NavTest, RoomAtOnFixtures) {
  const House two = TwoRooms();
  EXPECT_EQ(two.RoomAt(2, 1.5), 0);
  EXPECT_EQ(two.RoomAt(6, 1.5), 1);
  EXPECT_EQ(two.RoomAt(4, 1.5), 0);  // shared edge: the lower index
  EXPECT_EQ(two.RoomAt(8, 3), 1);    // corner of the house
  EXPECT_EQ(two.RoomAt(8.01, 1.5), -1);
  EXPECT_EQ(two.RoomAt(-0.01, 1.5), -1);
  EXPECT_EQ(two.RoomAt(2, 3.01), -1);
  const House l = LShape();
  EXPECT_EQ(l.RoomAt(0.7, 1), 0);
  EXPECT_EQ(l.RoomAt(4, 4), 1);
  EXPECT_EQ(l.RoomAt(4, 2), -1);  // the notch of the L is outside
  EXPECT_EQ(OneRoom().RoomAt(3.9, 2.9), 0);
  EXPECT_EQ(Corridor().RoomAt(7.9, 1.3), -1);
}

TEST(NavTest, IsFree) {
  House h = TwoRooms();
  h.objects.push_back(Fridge(0, 2.5, 1.5));
  const NavMap nav(h, AgentConfig{});
  EXPECT_TRUE(nav.IsFree(1, 1.5));
  EXPECT_TRUE(nav.IsFree(6, 1.5));
  EXPECT_TRUE(nav.IsFree(4, 1.5));  // in the doorway
  // In walls: the shared wall away from the door and the outer walls.
  EXPECT_FALSE(nav.IsFree(4, 0.5));
  EXPECT_FALSE(nav.IsFree(4, 2.5));
  EXPECT_FALSE(nav.IsFree(0.05, 1.5));
  EXPECT_FALSE(nav.IsFree(6, 2.95));
  // Within the body radius of a wall face (at x = 0.075) but not in it.
  EXPECT_FALSE(nav.IsFree(0.16, 1.5));
  EXPECT_TRUE(nav.IsFree(0.19, 1.5));
  // Within the door jambs' reach: the jamb ends at z = 1.
  EXPECT_FALSE(nav.IsFree(4, 1.05));
  EXPECT_TRUE(nav.IsFree(4, 1.15));
  // Outside the house.
  EXPECT_FALSE(nav.IsFree(-1, 1.5));
  EXPECT_FALSE(nav.IsFree(9, 1.5));
  EXPECT_FALSE(nav.IsFree(2, -0.5));
  EXPECT_FALSE(nav.IsFree(2, 50));
  // The fridge's footprint is x in [2.15, 2.85], z in [1.1, 1.9].
  EXPECT_FALSE(nav.IsFree(2.5, 1.5));
  EXPECT_FALSE(nav.IsFree(2.08, 1.5));  // 0.07 m from its west face
  EXPECT_FALSE(nav.IsFree(2.5, 1.97));  // 0.07 m from its south face
  EXPECT_TRUE(nav.IsFree(2.02, 1.5));   // 0.13 m away
  EXPECT_TRUE(nav.IsFree(2.5, 2.03));
  // Corner: 0.07 m from (2.15, 1.9) diagonally.
  EXPECT_FALSE(nav.IsFree(2.15 - 0.05, 1.9 + 0.05));
  EXPECT_TRUE(nav.IsFree(2.15 - 0.08, 1.9 + 0.08));
}

TEST(NavTest, ObjectBlocksByHeight) {
  const AgentConfig cfg;
  Object o = Fridge(0, 2, 1.5);
  EXPECT_TRUE(ObjectBlocks(o, cfg));
  Object rug = MakeObject("rug", 0, 2, 1.5, 0, 2.0, 0.01, 1.4, kWhite);
  EXPECT_FALSE(ObjectBlocks(rug, cfg));
  // Hung above the body (a picture from 1.6 m up).
  Object frame = MakeObject("picture_frame", 0, 2, 0.1, 0, 0.7, 0.5, 0.04, 0);
  frame.base_y = 1.6;
  EXPECT_FALSE(ObjectBlocks(frame, cfg));
  frame.base_y = 1.2;  // reaches into the body's height
  EXPECT_TRUE(ObjectBlocks(frame, cfg));
}

TEST(NavTest, CannotWalkThroughAWall) {
  const House h = OneRoom();
  const NavMap nav(h, AgentConfig{});
  // 0.3 m from the east wall's face (x = 3.925), facing it.
  const Pose p{3.625, 1.5, kEast};
  ASSERT_TRUE(nav.IsFree(p.x, p.z));
  const StepOutcome out = nav.Step(p, kForward);
  EXPECT_TRUE(out.collided);
  EXPECT_EQ(out.pose, p);
}

TEST(NavTest, RepeatedForwardsNeverCrossTheWallExceptThroughTheDoor) {
  const House h = TwoRooms();
  const NavMap nav(h, AgentConfig{});
  // Walks from points beside the door and level with it, at headings from
  // east-north-east to east-south-east: whenever a move crosses the line
  // x = 4 it does so inside the opening, at least a body radius from the
  // jambs (z in [1.1, 1.9]).
  int crossings = 0;
  for (double z0 : {0.3, 0.6, 0.8, 1.5, 2.2, 2.4, 2.7}) {
    for (int heading : {37, 38, 39, 0, 1, 2, 3}) {
      Pose p{1.0, z0, heading};
      ASSERT_TRUE(nav.IsFree(p.x, p.z));
      for (int k = 0; k < 30; ++k) {
        const StepOutcome out = nav.Step(p, kForward);
        const Pose& q = out.pose;
        EXPECT_TRUE(nav.IsFree(q.x, q.z));
        if ((p.x - 4) * (q.x - 4) < 0) {
          ++crossings;
          const double z4 = p.z + (q.z - p.z) * (4 - p.x) / (q.x - p.x);
          EXPECT_GE(z4, 1.1 - 1e-9) << z0 << " " << heading << " " << k;
          EXPECT_LE(z4, 1.9 + 1e-9) << z0 << " " << heading << " " << k;
        }
        p = q;
      }
      if (heading == 0 && (z0 < 1 || z0 > 2)) {
        EXPECT_LT(p.x, 4) << z0;  // straight east beside the door: stuck
        EXPECT_DOUBLE_EQ(p.x, 3.5) << z0;
      }
    }
  }
  EXPECT_GT(crossings, 0);  // the walks level with the door get through
}

TEST(NavTest, WalksThroughTheDoorIntoTheKitchen) {
  const House h = TwoRooms();
  const NavMap nav(h, AgentConfig{});
  Pose p{2, 1.5, kEast};
  ASSERT_EQ(h.RoomAt(p.x, p.z), 0);
  int moves = 0;
  for (int k = 0; k < 20; ++k) {
    const StepOutcome out = nav.Step(p, kForward);
    if (out.collided) break;
    ++moves;
    p = out.pose;
  }
  // From x = 2 to x = 7.5; x = 8 is the kitchen's east wall.
  EXPECT_EQ(moves, 11);
  EXPECT_DOUBLE_EQ(p.x, 7.5);
  EXPECT_DOUBLE_EQ(p.z, 1.5);
  EXPECT_EQ(h.RoomAt(p.x, p.z), 1);
  EXPECT_EQ(h.rooms[h.RoomAt(p.x, p.z)].type, RoomType::kKitchen);
}

TEST(NavTest, CannotWalkThroughABlockingObject) {
  House h = OneRoom();
  h.objects.push_back(Fridge(0, 2.5, 1.5));  // x in [2.15, 2.85]
  const NavMap nav(h, AgentConfig{});
  Pose p{0.5, 1.5, kEast};
  bool collided = false;
  for (int k = 0; k < 10; ++k) {
    const StepOutcome out = nav.Step(p, kForward);
    if (out.collided) {
      collided = true;
      EXPECT_EQ(out.pose, p);
    }
    p = out.pose;
  }
  EXPECT_TRUE(collided);
  EXPECT_DOUBLE_EQ(p.x, 2.0);  // 0.5, 1.0, 1.5, 2.0, then 2.5 is inside it
  EXPECT_LT(p.x, 2.15 - 0.1);
  // Without the fridge the same walk reaches the far wall.
  const House empty = OneRoom();
  const NavMap open(empty, AgentConfig{});
  Pose q{0.5, 1.5, kEast};
  for (int k = 0; k < 10; ++k) q = open.Step(q, kForward).pose;
  EXPECT_DOUBLE_EQ(q.x, 3.5);
}

TEST(NavTest, WalksOverARug) {
  House h = OneRoom();
  h.objects.push_back(MakeObject("rug", 0, 2.0, 1.5, 0, 2.0, 0.01, 1.4, kWhite));
  const AgentConfig cfg;
  ASSERT_LT(h.objects[0].TopY(), cfg.body_min_y_m);
  const NavMap nav(h, cfg);
  EXPECT_TRUE(nav.IsFree(2.0, 1.5));  // on the rug's centre
  const House empty = OneRoom();
  EXPECT_EQ(nav.obstacles().size(), NavMap(empty, cfg).obstacles().size());
  Pose p{0.5, 1.5, kEast};
  for (int k = 0; k < 6; ++k) {
    const StepOutcome out = nav.Step(p, kForward);
    EXPECT_FALSE(out.collided) << k;
    p = out.pose;
  }
  EXPECT_DOUBLE_EQ(p.x, 3.5);
}

TEST(NavTest, TurnsChangeOnlyTheHeadingModulo40) {
  const House h = OneRoom();
  const NavMap nav(h, AgentConfig{});
  const Pose p{1.25, 1.75, 0};
  StepOutcome out = nav.Step(p, kTurnLeft);
  EXPECT_FALSE(out.collided);
  EXPECT_EQ(out.pose.heading, 39);
  EXPECT_EQ(out.pose.x, p.x);
  EXPECT_EQ(out.pose.z, p.z);
  out = nav.Step(out.pose, kTurnRight);
  EXPECT_EQ(out.pose, p);
  out = nav.Step(Pose{1.25, 1.75, 39}, kTurnRight);
  EXPECT_EQ(out.pose.heading, 0);
  Pose q = p;
  for (int k = 0; k < 40; ++k) {
    q = nav.Step(q, kTurnRight).pose;
    EXPECT_EQ(q.heading, (k + 1) % 40);
  }
  EXPECT_EQ(q, p);
  for (int k = 0; k < 41; ++k) q = nav.Step(q, kTurnLeft).pose;
  EXPECT_EQ(q.heading, 39);
  EXPECT_EQ(q.x, p.x);
  EXPECT_EQ(q.z, p.z);
  // A turn next to a wall is still allowed (the body is round).
  const Pose by_wall{0.2, 1.5, kWest};
  ASSERT_TRUE(nav.IsFree(by_wall.x, by_wall.z));
  out = nav.Step(by_wall, kTurnRight);
  EXPECT_FALSE(out.collided);
  EXPECT_EQ(out.pose.heading, kWest + 1);
}

TEST(NavTest, StopChangesNothing) {
  const House h = OneRoom();
  const NavMap nav(h, AgentConfig{});
  for (const Pose& p : {Pose{1, 1, 0}, Pose{3.8, 2.8, 17}, Pose{0.2, 0.2, 39}}) {
    const StepOutcome out = nav.Step(p, kStop);
    EXPECT_EQ(out.pose, p);
    EXPECT_FALSE(out.collided);
  }
  EXPECT_THROW(nav.Step(Pose{1, 1, 0}, 4), InternalError);
}

TEST(NavTest, ForwardMovesAlongTheHeading) {
  const House h = OneRoom();
  const NavMap nav(h, AgentConfig{});
  StepOutcome out = nav.Step(Pose{1, 1, kSouth}, kForward);
  EXPECT_FALSE(out.collided);
  EXPECT_DOUBLE_EQ(out.pose.x, 1);
  EXPECT_DOUBLE_EQ(out.pose.z, 1.5);
  out = nav.Step(Pose{2, 1.5, 5}, kForward);  // 45 degrees: south-east
  EXPECT_NEAR(out.pose.x, 2 + 0.5 * std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(out.pose.z, 1.5 + 0.5 * std::sqrt(0.5), 1e-12);
  out = nav.Step(Pose{2, 1.5, 30}, kForward);  // 270 degrees: north
  EXPECT_DOUBLE_EQ(out.pose.x, 2);
  EXPECT_DOUBLE_EQ(out.pose.z, 1.0);
}

TEST(NavTest, MoveIsCheckedAlongItsPathNotOnlyAtItsEnd) {
  House h = OneRoom();
  // A 5 cm deep board across the path at x = 1.25: footprint x in
  // [1.225, 1.275], z in [1, 2].
  h.objects.push_back(
      MakeObject("refrigerator", 0, 1.25, 1.5, 1, 1.0, 1.8, 0.05, kWhite));
  const NavMap nav(h, AgentConfig{});
  ASSERT_TRUE(nav.IsFree(1.0, 1.5));  // start
  ASSERT_TRUE(nav.IsFree(1.5, 1.5));  // end of one step
  ASSERT_FALSE(nav.IsFree(1.25, 1.5));
  EXPECT_FALSE(nav.MoveFree(1.0, 1.5, 1.5, 1.5));
  const Pose p{1.0, 1.5, kEast};
  const StepOutcome out = nav.Step(p, kForward);
  EXPECT_TRUE(out.collided);
  EXPECT_EQ(out.pose, p);
  // Beside the board the same step is free.
  EXPECT_TRUE(nav.MoveFree(1.0, 2.3, 1.5, 2.3));
  EXPECT_FALSE(nav.Step(Pose{1.0, 2.3, kEast}, kForward).collided);
}

TEST(NavTest, GridCellsAreFreeIffTheirCentreIs) {
  House h = TwoRooms();
  h.objects.push_back(Fridge(0, 2.5, 1.5));
  const NavMap nav(h, AgentConfig{});
  EXPECT_EQ(nav.grid_nx(), 160);
  EXPECT_EQ(nav.grid_nz(), 60);
  EXPECT_DOUBLE_EQ(nav.grid_cell_m(), 0.05);
  int free = 0;
  for (int j = 0; j < nav.grid_nz(); ++j)
    for (int i = 0; i < nav.grid_nx(); ++i) {
      double x, z;
      nav.CellCenter(i, j, &x, &z);
      EXPECT_EQ(nav.CellFree(i, j), nav.IsFree(x, z)) << i << " " << j;
      free += nav.CellFree(i, j);
    }
  EXPECT_EQ(free, nav.NumFreeCells());
  // Two rooms of (4 - 0.35) x (3 - 0.35) free metres each, minus the
  // fridge inflated, plus the doorway: roughly.
  const double free_m2 = free * 0.05 * 0.05;
  EXPECT_GT(free_m2, 2 * 3.65 * 2.65 - 1.0);
  EXPECT_LT(free_m2, 2 * 3.65 * 2.65);
}

TEST(NavTest, CorridorDistanceIsTheStraightLine) {
  const House h = Corridor();
  const NavMap nav(h, AgentConfig{});
  const DistanceField f = nav.DistanceTo({CellAt(nav, 7.5, 0.6)});
  ASSERT_EQ(f.metres.size(), static_cast<size_t>(nav.grid_nx() * nav.grid_nz()));
  const double kTol = 2 * nav.grid_cell_m();
  EXPECT_NEAR(nav.Lookup(f, 0.5, 0.6), 7.0, kTol);
  EXPECT_NEAR(nav.Lookup(f, 3.5, 0.6), 4.0, kTol);
  EXPECT_NEAR(nav.Lookup(f, 7.5, 0.6), 0.0, 1e-6);
  // Off the centre line: still close to the Euclidean distance.
  EXPECT_NEAR(nav.Lookup(f, 0.5, 0.3), std::hypot(7.0, 0.3), kTol);
  // Distances grow along the corridor.
  EXPECT_LT(nav.Lookup(f, 5.0, 0.6), nav.Lookup(f, 4.0, 0.6));
}

TEST(NavTest, ConnMapMultiplierIsEqasMoveMultiplier) {
  const House h = Corridor();
  // 0.5 m steps on 0.05 m cells: the 40 headings cross 520 grid steps in
  // all (|di| + |dj| of each rounded move), so a grid step is 0.5 * 40 / 520.
  EXPECT_NEAR(NavMap(h, AgentConfig{}).ConnMapMetresPerCell(), 0.5 * 40 / 520, 1e-12);
  // Close to cell * pi / 4 whatever the step.
  AgentConfig c;
  c.step_m = 0.25;
  c.grid_cell_m = 0.03;
  EXPECT_NEAR(NavMap(h, c).ConnMapMetresPerCell(), 0.03 * M_PI / 4, 0.03 * 0.03);
}

TEST(NavTest, ConnMapCountsFourConnectedGridSteps) {
  const House h = Corridor();
  const NavMap nav(h, AgentConfig{});
  const DistanceField f = nav.ConnMapTo({CellAt(nav, 7.5, 0.6)});
  const double m = nav.ConnMapMetresPerCell();
  // 7 m along the corridor is 140 cells; 0.3 m aside adds 6 more (no
  // diagonal steps).
  EXPECT_NEAR(nav.Lookup(f, 0.5, 0.6), 140 * m, 1e-4);
  EXPECT_NEAR(nav.Lookup(f, 0.5, 0.3), 146 * m, 1e-4);
  EXPECT_NEAR(nav.Lookup(f, 7.5, 0.6), 0.0, 1e-6);
  EXPECT_LT(nav.Lookup(f, 5.0, 0.6), nav.Lookup(f, 4.0, 0.6));
  // Blocked beyond a wall: unreachable.
  const House two = TwoRoomsNoDoor();
  const NavMap nav2(two, AgentConfig{});
  const DistanceField g = nav2.ConnMapTo(nav2.CellsInRoom(0));
  EXPECT_EQ(nav2.Lookup(g, 6.0, 1.5), DistanceField::kUnreachable);
  EXPECT_EQ(nav2.Lookup(g, 1.0, 1.5), 0.f);
}

TEST(NavTest, ObjectRegionIsTheRingOfFreeCellsRightAroundIt) {
  House h = TwoRooms();
  h.objects.push_back(Fridge(0, 2.5, 1.5));
  const NavMap nav(h, AgentConfig{});
  const Rect fp = h.objects[0].Footprint();
  const std::vector<int> region = nav.ObjectRegionCells(0);
  ASSERT_FALSE(region.empty());
  bool north = false, south = false, east = false, west = false;
  for (int c : region) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    EXPECT_TRUE(nav.IsFree(x, z));
    EXPECT_EQ(h.RoomAt(x, z), 0);
    // The nearest free cells are a body radius (0.1 m) away; the ring
    // reaches one cell (and a cell's rounding) further.
    EXPECT_GE(fp.Distance(x, z), 0.1);
    EXPECT_LE(std::max({fp.x0 - x, x - fp.x1, fp.z0 - z, z - fp.z1}), 0.1 + 3 * nav.grid_cell_m());
    north |= z < fp.z0;
    south |= z > fp.z1;
    west |= x < fp.x0;
    east |= x > fp.x1;
  }
  EXPECT_TRUE(north && south && east && west);  // free-standing: all round it
  const DistanceField f = nav.ConnMapToObject(0);
  for (int c : region) EXPECT_EQ(f.metres[c], 0.f);
  // From the far end of the kitchen: through the door, in grid steps.
  const float far = nav.Lookup(f, 6.0, 2.5);
  EXPECT_GT(far, 0.8 * (6.0 - fp.x1));
  EXPECT_LT(far, 1.2 * (std::abs(6.0 - fp.x1) + 1.5));
}

TEST(NavTest, GeodesicThroughTheDoorMatchesTheHandComputedPath) {
  const House h = TwoRooms();
  const NavMap nav(h, AgentConfig{});
  const double cell = nav.grid_cell_m();
  auto expect_distance = [&](double sx, double sz, double tx, double tz,
                             double expected) {
    const DistanceField f = nav.DistanceTo({CellAt(nav, tx, tz)});
    EXPECT_NEAR(nav.Lookup(f, sx, sz), expected, 0.03 * expected + 2 * cell)
        << "(" << sx << ", " << sz << ") -> (" << tx << ", " << tz << ")";
  };
  // Straight through the middle of the door: the segment crosses x = 4 at
  // z = 1.5 and is clear of the jambs.
  expect_distance(2, 0.6, 6, 2.4, std::hypot(4.0, 1.8));
  expect_distance(1, 1.5, 7, 1.5, 6.0);
  // Round the jambs: from (2, 0.5) the body must pass the jamb ends (3.925,
  // 1) and (4.075, 1) at the body radius, so the path runs from the start
  // to (3.925, 1.1), along z = 1.1 to (4.075, 1.1) and on to the target
  // (this ignores the tangent shortcut round the jamb corners, under 2 mm).
  const double bend = std::hypot(3.925 - 2, 1.1 - 0.5) + 0.15 +
                      std::hypot(6 - 4.075, 1.1 - 0.5);
  expect_distance(2, 0.5, 6, 0.5, bend);
  // Far longer than the straight line through the wall.
  const DistanceField f = nav.DistanceTo({CellAt(nav, 6, 0.5)});
  EXPECT_GT(nav.Lookup(f, 2, 0.5), 4.1);
  // Symmetric: the field to the start gives the same value at the target.
  const DistanceField g = nav.DistanceTo({CellAt(nav, 2, 0.5)});
  EXPECT_NEAR(nav.Lookup(g, 6, 0.5), nav.Lookup(f, 2, 0.5), 2 * cell);
}

TEST(NavTest, GeodesicRoundTheCornerOfAnL) {
  const House h = LShape();
  const AgentConfig cfg;
  const NavMap nav(h, cfg);
  double cx, cz;
  testing::LShapeCorner(&cx, &cz);
  const double sx = 0.75, sz = 0.5, tx = 5.5, tz = 4.3;
  const double expected =
      testing::PathAroundPoint(sx, sz, cx, cz, tx, tz, cfg.radius_m);
  ASSERT_NEAR(expected, 7.408, 0.001);  // |S - C| + |C - T| = 7.287
  const DistanceField f = nav.DistanceTo({CellAt(nav, tx, tz)});
  EXPECT_NEAR(nav.Lookup(f, sx, sz), expected,
              0.03 * expected + 2 * nav.grid_cell_m());
}

TEST(NavTest, CellsWithoutAPathAreUnreachable) {
  const House h = TwoRoomsNoDoor();
  const NavMap nav(h, AgentConfig{});
  const DistanceField f = nav.DistanceTo(nav.CellsInRoom(0));
  EXPECT_EQ(nav.Lookup(f, 6, 1.5), DistanceField::kUnreachable);
  EXPECT_TRUE(std::isinf(nav.Lookup(f, 6, 1.5)));
  EXPECT_EQ(nav.Lookup(f, 2, 1.5), 0.0f);
  for (int c : nav.CellsInRoom(1))
    EXPECT_EQ(f.metres[c], DistanceField::kUnreachable);
  // Blocked cells are unreachable too.
  for (size_t c = 0; c < f.metres.size(); ++c) {
    const int i = static_cast<int>(c) % nav.grid_nx();
    const int j = static_cast<int>(c) / nav.grid_nx();
    if (!nav.CellFree(i, j)) {
      EXPECT_EQ(f.metres[c], DistanceField::kUnreachable);
    }
  }
  // With the door the kitchen is reachable.
  const House open = TwoRooms();
  const NavMap nav2(open, AgentConfig{});
  const DistanceField g = nav2.DistanceTo(nav2.CellsInRoom(0));
  EXPECT_TRUE(std::isfinite(nav2.Lookup(g, 6, 1.5)));
}

TEST(NavTest, CellsInRoomAndCellsNear) {
  House h = TwoRooms();
  h.objects.push_back(Fridge(0, 2.5, 1.5));
  const NavMap nav(h, AgentConfig{});
  const std::vector<int> room0 = nav.CellsInRoom(0);
  const std::vector<int> room1 = nav.CellsInRoom(1);
  EXPECT_FALSE(room0.empty());
  EXPECT_FALSE(room1.empty());
  for (int c : room0) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    EXPECT_EQ(h.RoomAt(x, z), 0);
    EXPECT_TRUE(nav.IsFree(x, z));
  }
  for (int c : room1) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    EXPECT_EQ(h.RoomAt(x, z), 1);
  }
  EXPECT_EQ(static_cast<int>(room0.size() + room1.size()), nav.NumFreeCells());
  const Rect fp = h.objects[0].Footprint();
  const std::vector<int> near = nav.CellsNear(fp, 0.3);
  EXPECT_FALSE(near.empty());
  for (int c : near) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    EXPECT_LE(fp.Distance(x, z), 0.3 + 1e-9);
    EXPECT_GE(fp.Distance(x, z), 0.1);  // inside the radius is not free
    EXPECT_TRUE(nav.IsFree(x, z));
  }
  EXPECT_TRUE(nav.CellsNear(fp, 0.05).empty());
}

TEST(NavTest, LookupOnABlockedCellNextToFreeSpace) {
  const House h = OneRoom();
  const NavMap nav(h, AgentConfig{});
  const DistanceField f = nav.DistanceTo({CellAt(nav, 2, 1.5)});
  // x = 0.12 is 0.045 m from the west wall's face: blocked, but free cells
  // start within two cells to the east.
  int i, j;
  nav.CellOf(0.12, 1.5, &i, &j);
  ASSERT_FALSE(nav.CellFree(i, j));
  const float v = nav.Lookup(f, 0.12, 1.5);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(v, 2 - 0.12, 0.03 * 2 + 2 * nav.grid_cell_m());
  // Deep in a wall (no free cell within two cells) there is no value.
  const House two = TwoRoomsNoDoor();
  const NavMap nav2(two, AgentConfig{});
  const DistanceField g = nav2.DistanceTo(nav2.CellsInRoom(0));
  EXPECT_EQ(nav2.Lookup(g, 4.0, 1.5), DistanceField::kUnreachable);
}

}  // namespace
}  // namespace nmc::sim
