// Unit tests of the LibTorch-free task layer: the sub-policy and EQA
// episodes on hand-made houses, the success definitions, plan-step goals and
// the target cache (returns and GAE: advantage_test.cc; the curriculum:
// curriculum_test.cc).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/json_util.h"
#include "nmc/core/rng.h"
#include "nmc/eqa/dataset.h"
#include "nmc/expert/lifting.h"
#include "nmc/expert/planner.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/nav.h"
#include "nmc/sim/test_houses.h"
#include "nmc/task/advantage.h"
#include "nmc/task/curriculum.h"
#include "nmc/task/eqa_task.h"
#include "nmc/task/subgoal_task.h"

namespace nmc::task {
namespace {

using sim::House;
using sim::Pose;
using sim::RoomType;
using namespace sim::testing;

constexpr int kEast = 0;    // +x
constexpr int kSouth = 10;  // +z
constexpr int kWest = 20;   // -x
constexpr int kNorth = 30;  // -z
constexpr int kWhite = 13;

// ---------------------------------------------------------------------------
// Fixtures

// A house and its NavMap (which points into the house, so neither moves).
struct World {
  explicit World(House h) : house(std::move(h)), nav(house, sim::AgentConfig{}) {}
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  House house;
  sim::NavMap nav;
};

// A refrigerator facing west (quarter turn 1): footprint x in [x - 0.35,
// x + 0.35], z in [z - 0.4, z + 0.4].
sim::Object Fridge(int room, double x, double z) {
  return MakeObject("refrigerator", room, x, z, /*quarter_turns=*/1, 0.8, 1.8, 0.7, kWhite);
}
int FridgeType() { return sim::ObjectTypeId("refrigerator"); }

// TwoRooms (living room 0 {0,0,4,3}, kitchen 1 {4,0,8,3}, door 0 on x = 4,
// z in [1, 2]) with a fridge against the kitchen's east wall: footprint
// x in [7.225, 7.925], z in [1.1, 1.9].
House TwoRoomsWithFridge() {
  House h = sim::testing::TwoRooms();
  h.objects.push_back(Fridge(1, 7.575, 1.5));
  return h;
}

// Living room 0 {0,0,4,3}, kitchen 1 {4,0,8,3}, living room 2 {8,0,12,3} in
// a row; door 0 on x = 4 and door 1 on x = 8, both z in [1, 2].
House LivingKitchenLiving() {
  return sim::testing::ThreeRoomRow("living_kitchen_living", RoomType::kLivingRoom,
                                    RoomType::kKitchen, RoomType::kLivingRoom);
}

SubgoalGoal ExitGoal(int start, int exit_room, int exit_door) {
  SubgoalGoal g;
  g.subgoal = expert::kExitRoomId;
  g.start_room = start;
  g.exit_room = exit_room;
  g.exit_door = exit_door;
  return g;
}
SubgoalGoal FindRoomGoal(RoomType type, int start) {
  SubgoalGoal g;
  g.subgoal = expert::FindRoomId(type);
  g.start_room = start;
  return g;
}
SubgoalGoal FindObjectGoal(int type, int start, int object) {
  SubgoalGoal g;
  g.subgoal = expert::FindObjectId(type);
  g.start_room = start;
  g.object = object;
  return g;
}

std::shared_ptr<const SubgoalTarget> MakeTarget(const World& w, const SubgoalGoal& g) {
  return std::make_shared<const SubgoalTarget>(w.nav, g);
}

// The reward of one action from `spawn` in a fresh episode; `ep` is left
// after it.
TaskStep OneStep(SubgoalEpisode* ep, const Pose& spawn, int action) {
  ep->Reset(spawn);
  return ep->Step(action);
}

// The shaped-reward checks every navigation task must pass, from a spawn
// `toward` facing the target (one step straight at it is progress on every
// cell) and `away` facing directly away.
void ExpectShaping(const World& w, const SubgoalGoal& goal, const Pose& toward,
                   const Pose& away, double expected_step_reward, double tolerance) {
  const RewardConfig rc;
  SubgoalEpisode ep(MakeTarget(w, goal), rc);
  ASSERT_TRUE(w.nav.IsFree(toward.x, toward.z));
  ASSERT_TRUE(w.nav.IsFree(away.x, away.z));
  const double d0 = [&] { ep.Reset(toward); return ep.distance(); }();
  const TaskStep fwd = OneStep(&ep, toward, sim::kForward);
  EXPECT_FALSE(fwd.collided);
  EXPECT_FALSE(fwd.done);
  EXPECT_GT(fwd.reward, 0);
  EXPECT_LT(ep.distance(), d0);
  EXPECT_NEAR(fwd.reward, expected_step_reward, tolerance);
  // The reward is the shaped term of the two distances.
  EXPECT_NEAR(fwd.reward, ShapedReward(rc, 0.5, d0, ep.distance(), false), 1e-12);
  const TaskStep back = OneStep(&ep, away, sim::kForward);
  EXPECT_FALSE(back.collided);
  EXPECT_LT(back.reward, 0);
  EXPECT_NEAR(back.reward, -expected_step_reward, tolerance);
  // A turn makes no progress.
  const TaskStep turn = OneStep(&ep, toward, sim::kTurnLeft);
  EXPECT_DOUBLE_EQ(turn.reward, 0.0);
  EXPECT_EQ(ep.actions(), 1);
}

// A blocked forward move costs exactly `collision` and leaves the pose.
void ExpectCollisionCost(const World& w, const SubgoalGoal& goal, const Pose& blocked) {
  RewardConfig rc;
  SubgoalEpisode ep(MakeTarget(w, goal), rc);
  ep.Reset(blocked);
  const double d0 = ep.distance();
  const TaskStep s = ep.Step(sim::kForward);
  EXPECT_TRUE(s.collided);
  EXPECT_FALSE(s.done);
  EXPECT_EQ(ep.pose(), blocked);
  EXPECT_EQ(ep.distance(), d0);
  EXPECT_DOUBLE_EQ(s.reward, -0.02);
  EXPECT_DOUBLE_EQ(s.reward, -rc.collision);
  EXPECT_EQ(ep.actions(), 1);
}

// Stop at `good` succeeds with reward 1, stop at `bad` fails with 0.
void ExpectStops(const World& w, const SubgoalGoal& goal, const Pose& good, const Pose& bad) {
  SubgoalEpisode ep(MakeTarget(w, goal), RewardConfig{});
  ep.Reset(good);
  TaskStep s = ep.Step(sim::kStop);
  EXPECT_TRUE(s.done);
  EXPECT_TRUE(s.success);
  EXPECT_DOUBLE_EQ(s.reward, 1.0);
  EXPECT_TRUE(ep.done());
  EXPECT_TRUE(ep.success());
  EXPECT_EQ(ep.actions(), 0);  // stop is not a movement action
  EXPECT_THROW(ep.Step(sim::kForward), InternalError);
  ep.Reset(bad);
  s = ep.Step(sim::kStop);
  EXPECT_TRUE(s.done);
  EXPECT_FALSE(s.success);
  EXPECT_DOUBLE_EQ(s.reward, 0.0);
  EXPECT_FALSE(ep.success());
}

// ---------------------------------------------------------------------------
// 1. Shaped rewards of the three sub-policy tasks

TEST(TaskSubgoalTest, ShapedRewardFormula) {
  const RewardConfig rc;
  EXPECT_DOUBLE_EQ(ShapedReward(rc, 0.5, 2.0, 1.5, false), 0.02);
  EXPECT_DOUBLE_EQ(ShapedReward(rc, 0.5, 1.5, 2.0, false), -0.02);
  EXPECT_DOUBLE_EQ(ShapedReward(rc, 0.5, 2.0, 2.0, true), -0.02);
  EXPECT_NEAR(ShapedReward(rc, 0.5, 2.0, 1.75, true), 0.01 - 0.02, 1e-15);
  RewardConfig custom;
  custom.progress_per_step = 0.1;
  custom.collision = 0.3;
  EXPECT_NEAR(ShapedReward(custom, 0.25, 1.0, 0.5, false), 0.2, 1e-15);
  EXPECT_NEAR(ShapedReward(custom, 0.25, 1.0, 1.0, true), -0.3, 1e-15);
}

TEST(TaskSubgoalTest, RewardConfigJson) {
  RewardConfig c;
  c.success = 2;
  c.progress_per_step = 0.05;
  c.collision = 0.1;
  const Json j = RewardConfigToJson(c);
  const RewardConfig back = RewardConfigFromJson(JsonReader(j, "test"));
  EXPECT_EQ(back.success, 2);
  EXPECT_EQ(back.progress_per_step, 0.05);
  EXPECT_EQ(back.collision, 0.1);
  const Json partial = {{"collision", 0.5}};
  EXPECT_EQ(RewardConfigFromJson(JsonReader(partial, "test")).success, 1.0);
  const Json negative = {{"collision", -0.5}};
  EXPECT_THROW(RewardConfigFromJson(JsonReader(negative, "test")), InputError);
  const Json unknown = {{"bonus", 0.5}};
  EXPECT_THROW(RewardConfigFromJson(JsonReader(unknown, "test")), InputError);
}

// One forward step along an axis moves 10 grid cells; the 16-connected
// geodesic is exact along an axis, so the reward is progress_per_step up
// to the field's few-percent error.
constexpr double kGeodesicTol = 0.02 * 0.03;

TEST(TaskSubgoalTest, ExitRoomShapedReward) {
  const World w(sim::testing::TwoRooms());
  const SubgoalGoal g = ExitGoal(0, 1, 0);
  ExpectShaping(w, g, {2.02, 1.5, kEast}, {2.02, 1.5, kWest}, 0.02, kGeodesicTol);
  // The living room's west wall is 0.5 m west of x = 0.5.
  ExpectCollisionCost(w, g, {0.5, 1.5, kWest});
  ExpectStops(w, g, {6.0, 1.5, kEast}, {2.0, 1.5, kEast});
}

TEST(TaskSubgoalTest, FindRoomShapedReward) {
  const World w(sim::testing::TwoRooms());
  const SubgoalGoal g = FindRoomGoal(RoomType::kKitchen, 0);
  ExpectShaping(w, g, {2.02, 1.5, kEast}, {2.02, 1.5, kWest}, 0.02, kGeodesicTol);
  ExpectCollisionCost(w, g, {2.0, 0.4, kNorth});  // north wall at z = 0
  ExpectStops(w, g, {6.0, 1.5, kEast}, {3.5, 1.5, kEast});
}

TEST(TaskSubgoalTest, FindObjectShapedReward) {
  const World w(TwoRoomsWithFridge());
  ASSERT_NO_THROW(sim::ValidateHouse(w.house, w.house.name));
  const SubgoalGoal g = FindObjectGoal(FridgeType(), 1, 0);
  // find-object measures EQA's connMap: an axis-aligned step crosses 10
  // grid cells, each worth ConnMapMetresPerCell() (about 0.039 m), so the
  // step earns 0.02 * 10 * cell / 0.5, within one cell.
  const double cell = w.nav.ConnMapMetresPerCell();
  EXPECT_GT(cell, 0.03);
  EXPECT_LT(cell, 0.05);
  ExpectShaping(w, g, {5.02, 1.5, kEast}, {5.02, 1.5, kWest}, 0.02 * 10 * cell / 0.5,
                0.02 * cell / 0.5 + 1e-12);
  ExpectCollisionCost(w, g, {6.0, 2.6, kSouth});  // south wall at z = 3
  // 0.5 m west of the fridge's front (x = 7.225) in the kitchen; 3 m away.
  ExpectStops(w, g, {6.725, 1.5, kEast}, {4.5, 1.5, kEast});
}

TEST(TaskSubgoalTest, EpisodeEndsAfterMaxActions) {
  const World w(sim::testing::TwoRooms());
  // Spawned at a successful pose: the cap still ends the episode without
  // success (success needs a stop).
  SubgoalEpisode ep(MakeTarget(w, ExitGoal(0, 1, 0)), RewardConfig{});
  EXPECT_EQ(kSubgoalMaxActions, 50);
  ep.Reset({6.0, 1.5, kEast});
  ASSERT_TRUE(ep.target().Success(ep.pose()));
  for (int i = 0; i < kSubgoalMaxActions - 1; ++i) {
    const TaskStep s = ep.Step(i % 2 ? sim::kTurnLeft : sim::kTurnRight);
    ASSERT_FALSE(s.done) << i;
    ASSERT_FALSE(ep.done()) << i;
  }
  const TaskStep last = ep.Step(sim::kTurnLeft);
  EXPECT_TRUE(last.done);
  EXPECT_FALSE(last.success);
  EXPECT_DOUBLE_EQ(last.reward, 0.0);  // no terminal reward
  EXPECT_TRUE(ep.done());
  EXPECT_FALSE(ep.success());
  EXPECT_EQ(ep.actions(), kSubgoalMaxActions);
  EXPECT_THROW(ep.Step(sim::kStop), InternalError);

  // A small cap with forward moves and collisions counted alike.
  SubgoalEpisode small(MakeTarget(w, ExitGoal(0, 1, 0)), RewardConfig{}, 3);
  small.Reset({0.5, 1.5, kWest});
  EXPECT_FALSE(small.Step(sim::kForward).done);  // blocked: still an action
  EXPECT_FALSE(small.Step(sim::kTurnLeft).done);
  const TaskStep s3 = small.Step(sim::kForward);
  EXPECT_TRUE(s3.done);
  EXPECT_FALSE(s3.success);
  // Reset starts a fresh episode.
  small.Reset({2.0, 1.5, kEast});
  EXPECT_FALSE(small.done());
  EXPECT_EQ(small.actions(), 0);
}

// ---------------------------------------------------------------------------
// 2. Success definitions

TEST(TaskSubgoalTest, ExitRoomSuccess) {
  const World w(LivingKitchenLiving());
  ASSERT_NO_THROW(sim::ValidateHouse(w.house, w.house.name));
  const Pose in0{2, 1.5, 0}, in1{6, 1.5, 0}, in2{10, 1.5, 0};
  // From the kitchen through the expert's door 1 into room 2.
  const SubgoalTarget expert_door(w.nav, ExitGoal(1, 2, 1));
  EXPECT_FALSE(expert_door.Success(in1));
  EXPECT_TRUE(expert_door.Success(in2));
  EXPECT_FALSE(expert_door.Success(in0));  // the other door's room
  // Its field leads to door 1: walking east from the kitchen's centre is
  // progress, and the far side of door 0 is further than the kitchen.
  EXPECT_LT(expert_door.DistanceAt(7.0, 1.5), expert_door.DistanceAt(5.0, 1.5));
  EXPECT_GT(expert_door.DistanceAt(3.0, 1.5), expert_door.DistanceAt(5.0, 1.5));
  EXPECT_LT(expert_door.DistanceAt(8.2, 1.5), 0.05);  // just beyond door 1
  // Any door: either neighbour succeeds, the kitchen does not.
  const SubgoalTarget any(w.nav, ExitGoal(1, -1, -1));
  EXPECT_FALSE(any.Success(in1));
  EXPECT_TRUE(any.Success(in0));
  EXPECT_TRUE(any.Success(in2));
  EXPECT_LT(any.DistanceAt(3.8, 1.5), 0.05);
  EXPECT_LT(any.DistanceAt(8.2, 1.5), 0.05);
  // Outside every room never succeeds.
  EXPECT_FALSE(any.Success({13, 1.5, 0}));
  // From room 0 (one door) into the kitchen.
  const SubgoalTarget from0(w.nav, ExitGoal(0, 1, 0));
  EXPECT_FALSE(from0.Success(in0));
  EXPECT_TRUE(from0.Success(in1));
  EXPECT_FALSE(from0.Success(in2));
  // exit-room needs a start room.
  EXPECT_THROW(SubgoalTarget(w.nav, ExitGoal(-1, -1, -1)), InternalError);
}

TEST(TaskSubgoalTest, FindRoomSuccess) {
  const World w(LivingKitchenLiving());
  const Pose in0{2, 1.5, 0}, in1{6, 1.5, 0}, in2{10, 1.5, 0};
  // find-room[living_room] from living room 0: its own room does not count.
  const SubgoalTarget living(w.nav, FindRoomGoal(RoomType::kLivingRoom, 0));
  EXPECT_FALSE(living.Success(in0));
  EXPECT_FALSE(living.Success(in1));
  EXPECT_TRUE(living.Success(in2));
  // ... and is not a target of the field: room 0 is about 4 m from room 2.
  EXPECT_GT(living.DistanceAt(2.0, 1.5), 5.0);
  EXPECT_LT(living.DistanceAt(10.0, 1.5), 1e-6);
  SubgoalEpisode ep(std::make_shared<const SubgoalTarget>(w.nav, living.goal()), RewardConfig{});
  EXPECT_LT(OneStep(&ep, {3.02, 1.5, kWest}, sim::kForward).reward, 0);  // away from room 2
  EXPECT_GT(OneStep(&ep, {6.02, 1.5, kEast}, sim::kForward).reward, 0);
  // find-room[kitchen] from room 2.
  const SubgoalTarget kitchen(w.nav, FindRoomGoal(RoomType::kKitchen, 2));
  EXPECT_TRUE(kitchen.Success(in1));
  EXPECT_FALSE(kitchen.Success(in0));
  EXPECT_FALSE(kitchen.Success(in2));
  // A type the house lacks (or only the start room has) has no target.
  EXPECT_THROW(SubgoalTarget(w.nav, FindRoomGoal(RoomType::kBedroom, 0)), InputError);
  EXPECT_THROW(SubgoalTarget(w.nav, FindRoomGoal(RoomType::kKitchen, 1)), InputError);
}

TEST(TaskSubgoalTest, UnreachableTargetIsFarButFinite) {
  const World w(sim::testing::TwoRoomsNoDoor());
  const SubgoalTarget t(w.nav, FindRoomGoal(RoomType::kKitchen, 0));
  EXPECT_DOUBLE_EQ(t.DistanceAt(2.0, 1.5), 1000.0);
  EXPECT_LT(t.DistanceAt(6.0, 1.5), 1e-6);
  SubgoalEpisode ep(std::make_shared<const SubgoalTarget>(w.nav, t.goal()), RewardConfig{});
  const TaskStep s = OneStep(&ep, {2.02, 1.5, kEast}, sim::kForward);
  EXPECT_TRUE(std::isfinite(s.reward));
  EXPECT_DOUBLE_EQ(s.reward, 0.0);
}

TEST(TaskSubgoalTest, FindObjectSuccessDistance) {
  const World w(TwoRoomsWithFridge());
  // The fridge's west face is x = 7.225, its z range [1.1, 1.9].
  const SubgoalTarget t(w.nav, FindObjectGoal(FridgeType(), 1, 0));
  EXPECT_TRUE(t.Success({7.225 - 0.74, 1.5, kWest}));  // heading does not matter
  EXPECT_FALSE(t.Success({7.225 - 0.76, 1.5, kEast}));
  EXPECT_TRUE(t.Success({7.0, 0.5, kEast}));  // 0.64 m from its north-west corner
  EXPECT_FALSE(t.Success({2.0, 1.5, kEast}));
  // object = -1 (every instance in the start room) succeeds alike and its
  // field is the same as the one instance's.
  const SubgoalTarget any(w.nav, FindObjectGoal(FridgeType(), 1, -1));
  EXPECT_TRUE(any.Success({6.6, 1.5, kEast}));
  EXPECT_FALSE(any.Success({6.4, 1.5, kEast}));
  EXPECT_DOUBLE_EQ(any.DistanceAt(5.0, 1.5), t.DistanceAt(5.0, 1.5));
  // The field is EQA's connMap distance to the object.
  EXPECT_NEAR(t.DistanceAt(5.0, 1.5),
              w.nav.Lookup(w.nav.ConnMapToObject(0), 5.0, 1.5), 1e-6);
  // A type not in the start room has no target.
  EXPECT_THROW(SubgoalTarget(w.nav, FindObjectGoal(FridgeType(), 0, -1)), InputError);
}

TEST(TaskSubgoalTest, FindObjectAcceptsAnyInstanceInTheAgentsRoom) {
  // Two fridges in the kitchen; the shaping measures to fridge 0 (east
  // wall) but stopping next to fridge 1 (north wall) succeeds too.
  House h = TwoRoomsWithFridge();
  h.objects.push_back(MakeObject("refrigerator", 1, 5.5, 0.425, 0, 0.8, 1.8, 0.7, kWhite));
  const World w(std::move(h));
  ASSERT_NO_THROW(sim::ValidateHouse(w.house, w.house.name));
  const SubgoalTarget t(w.nav, FindObjectGoal(FridgeType(), 1, 0));
  EXPECT_TRUE(t.Success({5.5, 1.3, kNorth}));  // 0.5 m south of fridge 1
  EXPECT_GT(t.DistanceAt(5.5, 1.3), 1.0);      // far from fridge 0
}

TEST(TaskSubgoalTest, FindObjectBehindAWallFails) {
  // A fridge in the kitchen against the shared wall (footprint x in
  // [4.075, 4.775], z in [0.1, 0.9]), south of the door (z in [1, 2]).
  House h = sim::testing::TwoRooms();
  h.objects.push_back(Fridge(1, 4.425, 0.5));
  const World w(std::move(h));
  ASSERT_NO_THROW(sim::ValidateHouse(w.house, w.house.name));
  const SubgoalTarget t(w.nav, FindObjectGoal(FridgeType(), 1, 0));
  // In the living room, 0.375 m from the footprint through the wall.
  const Pose behind{3.7, 0.5, kEast};
  ASSERT_TRUE(w.nav.IsFree(behind.x, behind.z));
  ASSERT_EQ(w.house.RoomAt(behind.x, behind.z), 0);
  ASSERT_LE(w.house.objects[0].Footprint().Distance(behind.x, behind.z), kFindObjectSuccessM);
  EXPECT_FALSE(t.Success(behind));
  // In the kitchen, 0.425 m east of it.
  const Pose beside{5.2, 0.5, kWest};
  ASSERT_TRUE(w.nav.IsFree(beside.x, beside.z));
  EXPECT_TRUE(t.Success(beside));
  // A stop behind the wall pays nothing.
  SubgoalEpisode ep(std::make_shared<const SubgoalTarget>(w.nav, t.goal()), RewardConfig{});
  ep.Reset(behind);
  const TaskStep s = ep.Step(sim::kStop);
  EXPECT_TRUE(s.done);
  EXPECT_FALSE(s.success);
  EXPECT_DOUBLE_EQ(s.reward, 0.0);
}

// ---------------------------------------------------------------------------
// 3. Goals of lifted plan steps

expert::ExpertPath PlanFrom(const House& h, const Pose& start, const expert::Goal& goal) {
  const sim::NavMap nav(h, sim::AgentConfig{});
  expert::ExpertPath p;
  EXPECT_TRUE(nav.IsFree(start.x, start.z));
  EXPECT_TRUE(expert::PlanPath(nav, start, goal, expert::PlannerConfig{}, &p));
  return p;
}

TEST(TaskGoalTest, GoalOfLiftedRowHousePlan) {
  // Bedroom 0 {0,0,4,3}, hallway 1 {4,0,8,3}, kitchen 2 {8,0,12,3}; door 0
  // on x = 4, door 1 on x = 8; a fridge against the kitchen's east wall.
  House h = sim::testing::ThreeRoomRow("row", RoomType::kBedroom, RoomType::kHallway, RoomType::kKitchen);
  h.objects.push_back(Fridge(2, 11.575, 1.5));
  const World w(std::move(h));
  expert::Goal goal;
  goal.x = 10.7;
  goal.z = 1.5;
  goal.heading = kEast;
  goal.radius_m = 0.3;
  eqa::QuestionRecord rec;
  rec.question.target_object = 0;
  rec.question.target_room = 2;
  rec.path = PlanFrom(w.house, {1.0, 1.5, kEast}, goal);
  ASSERT_GT(rec.path.poses.size(), 2u);
  rec.plan = expert::LiftPath(w.house, rec.path, 0);
  ASSERT_EQ(rec.plan.Subgoals(),
            (std::vector<int>{expert::kExitRoomId, expert::kExitRoomId,
                              expert::FindObjectId(FridgeType()), expert::kAnswerId}));
  const auto& steps = rec.plan.steps;

  const SubgoalGoal g0 = GoalOfPlanStep(w.house, rec, steps[0]);
  EXPECT_EQ(g0.subgoal, expert::kExitRoomId);
  EXPECT_EQ(g0.start_room, 0);
  EXPECT_EQ(g0.exit_room, 1);
  EXPECT_EQ(g0.exit_door, 0);
  EXPECT_EQ(g0.object, -1);
  const SubgoalGoal g1 = GoalOfPlanStep(w.house, rec, steps[1]);
  EXPECT_EQ(g1.subgoal, expert::kExitRoomId);
  EXPECT_EQ(g1.start_room, 1);
  EXPECT_EQ(g1.exit_room, 2);
  EXPECT_EQ(g1.exit_door, 1);  // not door 0, which the hallway also has
  const SubgoalGoal g2 = GoalOfPlanStep(w.house, rec, steps[2]);
  EXPECT_EQ(g2.subgoal, expert::FindObjectId(FridgeType()));
  EXPECT_EQ(g2.start_room, 2);
  EXPECT_EQ(g2.object, 0);
  EXPECT_EQ(g2.exit_room, -1);
  EXPECT_EQ(g2.exit_door, -1);
  const SubgoalGoal g3 = GoalOfPlanStep(w.house, rec, steps[3]);
  EXPECT_EQ(g3.subgoal, expert::kAnswerId);
  EXPECT_EQ(g3.start_room, 2);

  // The expert succeeds at each exit-room step's stopping pose, not at its
  // first pose, and the field shrinks along the step.
  for (int k = 0; k < 2; ++k) {
    const SubgoalTarget t(w.nav, GoalOfPlanStep(w.house, rec, steps[k]));
    const Pose& first = rec.path.poses[steps[k].start];
    const Pose& stop = rec.path.poses[steps[k].end];
    EXPECT_FALSE(t.Success(first)) << k;
    EXPECT_TRUE(t.Success(stop)) << k;
    EXPECT_LT(t.DistanceAt(stop.x, stop.z), t.DistanceAt(first.x, first.z)) << k;
  }
}

TEST(TaskGoalTest, ExitDoorIsTheOneThePathCrossed) {
  // A living room {0,0,4,6} and a kitchen {4,0,8,6} joined by two doors on
  // x = 4: door 0 at z in [0.5, 1.5], door 1 at z in [4.5, 5.5]. Lifting
  // calls the first step find-room[kitchen] (two doors); relabelled
  // exit-room, its door is the one the expert went through.
  House h = EmptyHouse("two_doors");
  h.rooms.push_back({RoomType::kLivingRoom, {0, 0, 4, 6}});
  h.rooms.push_back({RoomType::kKitchen, {4, 0, 8, 6}});
  h.doors.push_back(MakeDoor(0, 1, 4, 0.5, 4, 1.5));
  h.doors.push_back(MakeDoor(0, 1, 4, 4.5, 4, 5.5));
  h.objects.push_back(Fridge(1, 7.575, 3.0));
  const World w(std::move(h));
  ASSERT_NO_THROW(sim::ValidateHouse(w.house, w.house.name));
  for (int door : {0, 1}) {
    const double z = door == 0 ? 1.0 : 5.0;
    expert::Goal goal;
    goal.x = 6.0;
    goal.z = z;
    goal.heading = kEast;
    eqa::QuestionRecord rec;
    rec.question.target_object = 0;
    rec.path = PlanFrom(w.house, {1.0, z, kEast}, goal);
    ASSERT_GT(rec.path.poses.size(), 2u);
    rec.plan = expert::LiftPath(w.house, rec.path, 0);
    ASSERT_GE(rec.plan.steps.size(), 2u);
    const SubgoalGoal fr = GoalOfPlanStep(w.house, rec, rec.plan.steps[0]);
    EXPECT_EQ(fr.subgoal, expert::FindRoomId(RoomType::kKitchen));
    EXPECT_EQ(fr.start_room, 0);
    EXPECT_EQ(fr.exit_door, -1);
    expert::PlanStep step = rec.plan.steps[0];
    step.subgoal = expert::kExitRoomId;
    const SubgoalGoal g = GoalOfPlanStep(w.house, rec, step);
    EXPECT_EQ(g.start_room, 0) << door;
    EXPECT_EQ(g.exit_room, 1) << door;
    EXPECT_EQ(g.exit_door, door);
  }
}

// ---------------------------------------------------------------------------
// 4. TargetCache

TEST(TaskTargetCacheTest, SharesTargetsPerNavAndGoal) {
  const World w(sim::testing::TwoRooms());
  TargetCache cache;
  const SubgoalGoal exit = ExitGoal(0, 1, 0);
  const auto a = cache.Get(w.nav, exit);
  const auto b = cache.Get(w.nav, exit);
  EXPECT_EQ(a, b);
  EXPECT_EQ(cache.size(), 1u);
  const auto c = cache.Get(w.nav, FindRoomGoal(RoomType::kKitchen, 0));
  EXPECT_NE(a, c);
  EXPECT_EQ(cache.size(), 2u);
  // Goals that differ in one field only are different targets.
  const auto d = cache.Get(w.nav, ExitGoal(0, -1, -1));
  EXPECT_NE(a, d);
  EXPECT_EQ(d->goal().exit_room, -1);
  // Another NavMap of the same house is another key.
  const sim::NavMap other(w.house, sim::AgentConfig{});
  const auto e = cache.Get(other, exit);
  EXPECT_NE(a, e);
  EXPECT_EQ(&e->nav(), &other);
  EXPECT_EQ(cache.size(), 4u);
  EXPECT_EQ(cache.Get(w.nav, exit), a);
  // A throwing goal caches nothing.
  EXPECT_THROW(cache.Get(w.nav, FindRoomGoal(RoomType::kGym, 0)), InputError);
  EXPECT_EQ(cache.size(), 4u);
}

TEST(TaskTargetCacheTest, BoundedSize) {
  const World w(sim::testing::TwoRooms());
  TargetCache cache(2);
  const auto a = cache.Get(w.nav, ExitGoal(0, 1, 0));
  cache.Get(w.nav, ExitGoal(0, -1, -1));
  EXPECT_LE(cache.size(), 2u);
  cache.Get(w.nav, FindRoomGoal(RoomType::kKitchen, 0));
  EXPECT_LE(cache.size(), 2u);
  // A handed-out target outlives the clearing.
  EXPECT_EQ(a->goal().exit_room, 1);
  EXPECT_TRUE(a->Success({6, 1.5, 0}));
}

// ---------------------------------------------------------------------------
// 5. EqaEpisode

TEST(TaskEqaTest, DistanceIsEqasConnMap) {
  const World w(TwoRoomsWithFridge());
  eqa::QuestionRecord rec;
  rec.question.target_object = 0;
  const TargetDistance d(w.nav, rec);
  const sim::DistanceField f = w.nav.ConnMapToObject(0);
  EXPECT_NEAR(d.At(2.0, 1.5), w.nav.Lookup(f, 2.0, 1.5), 1e-6);
  EXPECT_GT(d.At(2.0, 1.5), d.At(6.0, 1.5));
  EXPECT_LT(d.At(6.9, 1.5), 0.2);
  // Off the grid's reach: the straight-line distance to the footprint.
  const World nodoor([] {
    House h = sim::testing::TwoRoomsNoDoor();
    h.objects.push_back(Fridge(1, 7.575, 1.5));
    return h;
  }());
  const TargetDistance far(nodoor.nav, rec);
  EXPECT_NEAR(far.At(2.0, 1.5), 7.225 - 2.0, 1e-9);
}

TEST(TaskEqaTest, EpisodeRewardsStopAndCap) {
  const World w(TwoRoomsWithFridge());
  eqa::QuestionRecord rec;
  rec.question.target_object = 0;
  const auto dist = std::make_shared<const TargetDistance>(w.nav, rec);
  const RewardConfig rc;
  EqaEpisode ep(w.nav, dist, rc, 5);
  // Toward the object (east, through the door) is positive, away negative.
  ep.Reset({2.02, 1.5, kEast});
  const double d0 = ep.distance();
  EXPECT_NEAR(d0, dist->At(2.02, 1.5), 1e-12);
  TaskStep s = ep.Step(sim::kForward);
  EXPECT_GT(s.reward, 0);
  EXPECT_LT(ep.distance(), d0);
  EXPECT_NEAR(s.reward, ShapedReward(rc, 0.5, d0, ep.distance(), false), 1e-12);
  EXPECT_FALSE(s.done);
  ep.Reset({2.02, 1.5, kWest});
  s = ep.Step(sim::kForward);
  EXPECT_LT(s.reward, 0);
  // A blocked move costs exactly the collision penalty.
  ep.Reset({0.5, 1.5, kWest});
  s = ep.Step(sim::kForward);
  EXPECT_TRUE(s.collided);
  EXPECT_DOUBLE_EQ(s.reward, -0.02);
  EXPECT_EQ(ep.pose(), (Pose{0.5, 1.5, kWest}));
  // Stop ends the episode, pays nothing, and is not a movement action.
  ep.Reset({2.02, 1.5, kEast});
  ep.Step(sim::kForward);
  s = ep.Step(sim::kStop);
  EXPECT_TRUE(s.done);
  EXPECT_DOUBLE_EQ(s.reward, 0.0);
  EXPECT_TRUE(ep.done());
  EXPECT_TRUE(ep.stopped());
  EXPECT_EQ(ep.actions(), 1);
  EXPECT_THROW(ep.Step(sim::kForward), InternalError);
  // The cap ends it without a stop.
  ep.Reset({2.02, 1.5, kEast});
  EXPECT_FALSE(ep.stopped());
  for (int i = 0; i < 4; ++i) ASSERT_FALSE(ep.Step(sim::kTurnLeft).done) << i;
  s = ep.Step(sim::kTurnLeft);
  EXPECT_TRUE(s.done);
  EXPECT_TRUE(ep.done());
  EXPECT_FALSE(ep.stopped());
  EXPECT_EQ(ep.actions(), 5);
  // The answer's reward.
  EXPECT_DOUBLE_EQ(ep.FinishAnswer(true), rc.success);
  EXPECT_DOUBLE_EQ(ep.FinishAnswer(false), 0.0);
  // The default cap is EQA's 100.
  EqaEpisode def(w.nav, dist, rc);
  def.Reset({2.02, 1.5, kEast});
  for (int i = 0; i < kEqaMaxActions - 1; ++i) ASSERT_FALSE(def.Step(sim::kTurnRight).done);
  EXPECT_TRUE(def.Step(sim::kTurnRight).done);
  EXPECT_FALSE(def.stopped());
}


TEST(TaskIdealTest, IdealSubPolicyWalksToTheFridgeAndStops) {
  const sim::House h = TwoRoomsWithFridge();
  const sim::NavMap nav(h, sim::AgentConfig{});
  SubgoalGoal g;
  g.subgoal = expert::FindObjectId(sim::ObjectTypeId("refrigerator"));
  g.start_room = 1;
  auto target = std::make_shared<const SubgoalTarget>(nav, g);
  // Facing the fridge: forward; facing away: a turn, the shorter way round.
  EXPECT_EQ(IdealAction(*target, {5.0, 1.5, 0}), sim::kForward);
  // Heading 21 is 19 right turns (increments) from east and 21 left ones.
  EXPECT_EQ(IdealAction(*target, {5.0, 1.5, 21}), sim::kTurnRight);
  EXPECT_EQ(IdealAction(*target, {5.0, 1.5, 19}), sim::kTurnLeft);
  EXPECT_EQ(IdealAction(*target, {7.0, 1.5, 0}), sim::kStop);  // within 0.75 m
  // Followed from the kitchen's west end it succeeds well within the cap.
  SubgoalEpisode e(target, RewardConfig{});
  e.Reset({4.3, 1.5, 20});
  while (!e.done()) e.Step(IdealAction(*target, e.pose()));
  EXPECT_TRUE(e.success());
  EXPECT_LT(e.actions(), 30);
}

}  // namespace
}  // namespace nmc::task
