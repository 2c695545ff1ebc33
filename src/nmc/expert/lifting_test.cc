#include "nmc/expert/lifting.h"

#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/env/env.h"
#include "nmc/expert/planner.h"
#include "nmc/expert/targets.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/nav.h"
#include "nmc/sim/test_houses.h"

namespace nmc::expert {
namespace {

using sim::House;
using sim::Pose;
using sim::RoomType;
using namespace sim::testing;

constexpr int kEast = 0;
constexpr int kWest = 20;
constexpr int kNorth = 30;
constexpr int kWhite = 13;
constexpr int kRed = 10;

// The paper's example: a bedroom {0,0,4,4} (room 0, one door) and a
// bathroom {0,4,4,8} (room 2) off a hallway {4,0,6,8} (room 1, three doors)
// that leads east to a living room {6,0,10,8} (room 3) with a fireplace
// against its east wall, facing west.
House PaperHouse() {
  House h = EmptyHouse("paper_example");
  h.rooms.push_back({RoomType::kBedroom, {0, 0, 4, 4}});
  h.rooms.push_back({RoomType::kHallway, {4, 0, 6, 8}});
  h.rooms.push_back({RoomType::kBathroom, {0, 4, 4, 8}});
  h.rooms.push_back({RoomType::kLivingRoom, {6, 0, 10, 8}});
  h.doors.push_back(MakeDoor(0, 1, 4, 1.5, 4, 2.5));
  h.doors.push_back(MakeDoor(2, 1, 4, 5.5, 4, 6.5));
  h.doors.push_back(MakeDoor(1, 3, 6, 3.5, 6, 4.5));
  // Footprint x in [9.475, 9.925], z in [3.25, 4.75].
  h.objects.push_back(MakeObject("fireplace", 3, 9.7, 4.0, /*quarter_turns=*/1,
                                 1.5, 1.1, 0.45, kRed));
  return h;
}

// A bedroom {0,0,4,3} (room 0, one door), a hallway {4,0,8,3} (room 1, two
// doors) and a kitchen {8,0,12,3} (room 2) in a row, with a fridge against
// the kitchen's east wall facing west (footprint x in [11.225, 11.925]).
House RowHouse() {
  House h = sim::testing::ThreeRoomRow("row", RoomType::kBedroom, RoomType::kHallway, RoomType::kKitchen);
  h.objects.push_back(MakeObject("refrigerator", 2, 11.575, 1.5, 1, 0.8, 1.8,
                                 0.7, kWhite));
  return h;
}
// In front of the fridge, facing it.
Goal FridgeGoal() {
  Goal g;
  g.x = 10.7;
  g.z = 1.5;
  g.heading = kEast;
  g.radius_m = 0.3;
  return g;
}

ExpertPath PlanFrom(const House& h, const Pose& start, const Goal& goal) {
  const sim::NavMap nav(h, sim::AgentConfig{});
  ExpertPath p;
  EXPECT_TRUE(nav.IsFree(start.x, start.z));
  EXPECT_TRUE(PlanPath(nav, start, goal, PlannerConfig{}, &p));
  EXPECT_TRUE(ReplayMatches(nav, p));
  return p;
}

int FindObject(const char* name) { return FindObjectId(sim::ObjectTypeId(name)); }

// The span invariants of every plan, and its sub-trajectories.
void ExpectConsistent(const House& h, const ExpertPath& path, const Plan& plan,
                      int target) {
  ASSERT_GE(plan.steps.size(), 2u);
  const int last = static_cast<int>(path.poses.size()) - 1;
  EXPECT_EQ(plan.steps.front().start, 0);
  for (size_t k = 0; k + 1 < plan.steps.size(); ++k)
    EXPECT_EQ(plan.steps[k].end, plan.steps[k + 1].start) << "step " << k;
  const PlanStep& answer = plan.steps.back();
  EXPECT_EQ(answer.subgoal, kAnswerId);
  EXPECT_EQ(answer.start, last);
  EXPECT_EQ(answer.end, last);
  const PlanStep& find = plan.steps[plan.steps.size() - 2];
  EXPECT_EQ(find.subgoal, FindObjectId(h.objects[target].type));
  EXPECT_EQ(find.end, last);
  // Every step but the last two covers exactly one room run: its poses are
  // in one room and it ends at the first pose of the next room.
  for (size_t k = 0; k + 2 < plan.steps.size(); ++k) {
    const PlanStep& s = plan.steps[k];
    ASSERT_LT(s.start, s.end) << k;
    const int room = h.RoomAt(path.poses[s.start].x, path.poses[s.start].z);
    for (int i = s.start; i < s.end; ++i)
      EXPECT_EQ(h.RoomAt(path.poses[i].x, path.poses[i].z), room) << k << " " << i;
    EXPECT_NE(h.RoomAt(path.poses[s.end].x, path.poses[s.end].z), room) << k;
  }
  // The find-object step runs in the target's room.
  for (int i = find.start; i <= find.end; ++i)
    EXPECT_EQ(h.RoomAt(path.poses[i].x, path.poses[i].z), h.objects[target].room) << i;

  const std::vector<SubTrajectory> subs = SubTrajectories(path, plan);
  ASSERT_EQ(subs.size(), plan.steps.size() - 1);  // answer has none
  for (size_t k = 0; k < subs.size(); ++k) {
    const SubTrajectory& t = subs[k];
    const PlanStep& s = plan.steps[k];
    EXPECT_EQ(t.subgoal, s.subgoal);
    ASSERT_EQ(t.poses.size(), t.actions.size()) << k;
    ASSERT_EQ(static_cast<int>(t.poses.size()), s.end - s.start + 1) << k;
    EXPECT_EQ(t.actions.back(), sim::kStop) << k;
    for (size_t i = 0; i < t.poses.size(); ++i)
      EXPECT_EQ(t.poses[i], path.poses[s.start + i]) << k << " " << i;
    for (size_t i = 0; i + 1 < t.actions.size(); ++i) {
      EXPECT_EQ(t.actions[i], path.actions[s.start + i]) << k << " " << i;
      EXPECT_NE(t.actions[i], sim::kStop) << k << " " << i;
    }
  }
}

TEST(LiftingTest, PaperExample) {
  const House h = PaperHouse();
  ASSERT_NO_THROW(sim::ValidateHouse(h, h.name));
  ASSERT_EQ(h.DoorsOf(0).size(), 1u);
  ASSERT_EQ(h.DoorsOf(1).size(), 3u);
  // The target pose in front of the fireplace, as the dataset builder finds
  // it.
  const env::HouseWorld world(h, sim::AgentConfig{});
  TargetPose target;
  ASSERT_TRUE(FindTargetPose(world, 0, TargetConfig{}, &target));
  EXPECT_GT(target.coverage, 0.0);
  EXPECT_EQ(h.RoomAt(target.pose.x, target.pose.z), 3);
  EXPECT_LE(h.objects[0].Footprint().Distance(target.pose.x, target.pose.z),
            TargetConfig{}.near_m + 0.05);
  Goal goal;
  goal.x = target.pose.x;
  goal.z = target.pose.z;
  goal.heading = target.pose.heading;
  goal.radius_m = 0.3;
  const ExpertPath path = PlanFrom(h, {1.5, 2.0, kWest}, goal);
  ASSERT_FALSE(path.poses.empty());
  const Plan plan = LiftPath(h, path, 0);
  EXPECT_EQ(plan.Subgoals(),
            (std::vector<int>{kExitRoomId, FindRoomId(RoomType::kLivingRoom),
                              FindObject("fireplace"), kAnswerId}));
  std::vector<std::string> names;
  for (int id : plan.Subgoals()) names.push_back(SubgoalName(id));
  EXPECT_EQ(names, (std::vector<std::string>{"exit-room", "find-room[living_room]",
                                             "find-object[fireplace]", "answer"}));
  ExpectConsistent(h, path, plan, 0);
  // The hallway run starts at the first pose east of the bedroom's cell.
  const int hall = plan.steps[1].start;
  EXPECT_EQ(h.RoomAt(path.poses[hall].x, path.poses[hall].z), 1);
  EXPECT_EQ(h.RoomAt(path.poses[hall - 1].x, path.poses[hall - 1].z), 0);
}

TEST(LiftingTest, Rule1SpawnInTheTargetRoom) {
  const House h = RowHouse();
  const ExpertPath path = PlanFrom(h, {9.0, 2.5, kWest}, FridgeGoal());
  const Plan plan = LiftPath(h, path, 0);
  EXPECT_EQ(plan.Subgoals(), (std::vector<int>{FindObject("refrigerator"), kAnswerId}));
  ExpectConsistent(h, path, plan, 0);
  EXPECT_EQ(plan.steps[0].start, 0);
  EXPECT_EQ(plan.steps[0].end, path.size() - 1);
}

TEST(LiftingTest, Rule2aSpawnRoomWithOneDoorIsExitRoom) {
  House h = sim::testing::TwoRooms();  // living room (one door), kitchen
  h.objects.push_back(MakeObject("refrigerator", 1, 7.575, 1.5, 1, 0.8, 1.8, 0.7, kWhite));
  Goal goal = FridgeGoal();
  goal.x = 6.7;
  const ExpertPath path = PlanFrom(h, {1.0, 0.6, kNorth}, goal);
  const Plan plan = LiftPath(h, path, 0);
  EXPECT_EQ(plan.Subgoals(),
            (std::vector<int>{kExitRoomId, FindObject("refrigerator"), kAnswerId}));
  ExpectConsistent(h, path, plan, 0);
}

TEST(LiftingTest, Rule2bTwoDoorRoomEnteredByOneIsExitRoom) {
  const House h = RowHouse();
  ASSERT_EQ(h.DoorsOf(1).size(), 2u);
  const ExpertPath path = PlanFrom(h, {1.0, 1.5, kEast}, FridgeGoal());
  const Plan plan = LiftPath(h, path, 0);
  // Bedroom: one door (rule 2a); hallway: two doors, came in by one (2b).
  EXPECT_EQ(plan.Subgoals(), (std::vector<int>{kExitRoomId, kExitRoomId,
                                               FindObject("refrigerator"), kAnswerId}));
  ExpectConsistent(h, path, plan, 0);
}

TEST(LiftingTest, SpawnRoomWithTwoDoorsIsFindRoom) {
  const House h = RowHouse();
  const ExpertPath path = PlanFrom(h, {6.0, 0.6, kNorth}, FridgeGoal());
  const Plan plan = LiftPath(h, path, 0);
  EXPECT_EQ(plan.Subgoals(), (std::vector<int>{FindRoomId(RoomType::kKitchen),
                                               FindObject("refrigerator"), kAnswerId}));
  ExpectConsistent(h, path, plan, 0);
}

TEST(LiftingTest, ThreeDoorHallwayEnteredByOneIsFindRoom) {
  // From the bathroom through the paper house's hallway.
  const House h = PaperHouse();
  Goal goal;
  goal.x = 8.9;
  goal.z = 4.0;
  goal.heading = kEast;
  const ExpertPath path = PlanFrom(h, {2.0, 6.0, kNorth}, goal);
  const Plan plan = LiftPath(h, path, 0);
  EXPECT_EQ(plan.Subgoals(),
            (std::vector<int>{kExitRoomId, FindRoomId(RoomType::kLivingRoom),
                              FindObject("fireplace"), kAnswerId}));
  ExpectConsistent(h, path, plan, 0);
  // Spawned in the hallway itself (three doors): find-room as well.
  const ExpertPath from_hall = PlanFrom(h, {5.0, 7.0, kNorth}, goal);
  EXPECT_EQ(LiftPath(h, from_hall, 0).Subgoals(),
            (std::vector<int>{FindRoomId(RoomType::kLivingRoom),
                              FindObject("fireplace"), kAnswerId}));
}

TEST(LiftingTest, HandMadePathHasExactSpans) {
  const House h = RowHouse();
  // Poses along z = 1.5; x = 4.0 is on the shared edge and goes to the
  // bedroom (the lower index).
  const double xs[] = {1.0, 2.0, 3.0, 4.0, 4.5, 6.0, 7.9, 8.1, 9.0, 10.0};
  ExpertPath path;
  for (double x : xs) {
    path.poses.push_back({x, 1.5, kEast});
    path.actions.push_back(sim::kForward);
  }
  path.actions.back() = sim::kStop;
  const Plan plan = LiftPath(h, path, 0);
  ASSERT_EQ(plan.steps.size(), 4u);
  const int want[4][3] = {{kExitRoomId, 0, 4},
                          {kExitRoomId, 4, 7},
                          {FindObject("refrigerator"), 7, 9},
                          {kAnswerId, 9, 9}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(plan.steps[k].subgoal, want[k][0]) << k;
    EXPECT_EQ(plan.steps[k].start, want[k][1]) << k;
    EXPECT_EQ(plan.steps[k].end, want[k][2]) << k;
  }
  const std::vector<SubTrajectory> subs = SubTrajectories(path, plan);
  ASSERT_EQ(subs.size(), 3u);
  EXPECT_EQ(subs[0].poses.size(), 5u);
  EXPECT_EQ(subs[0].actions, (std::vector<int>{0, 0, 0, 0, 3}));
  EXPECT_EQ(subs[1].poses.front(), path.poses[4]);
  EXPECT_EQ(subs[1].poses.back(), path.poses[7]);
  EXPECT_EQ(subs[2].actions, (std::vector<int>{0, 0, 3}));
  // A one-pose path in the target room: find-object with an empty span.
  ExpertPath one;
  one.poses = {{10.0, 1.5, kEast}};
  one.actions = {sim::kStop};
  const Plan p1 = LiftPath(h, one, 0);
  ASSERT_EQ(p1.steps.size(), 2u);
  EXPECT_EQ(p1.steps[0].subgoal, FindObject("refrigerator"));
  EXPECT_EQ(p1.steps[0].start, 0);
  EXPECT_EQ(p1.steps[0].end, 0);
  const std::vector<SubTrajectory> s1 = SubTrajectories(one, p1);
  ASSERT_EQ(s1.size(), 1u);
  EXPECT_EQ(s1[0].poses.size(), 1u);
  EXPECT_EQ(s1[0].actions, (std::vector<int>{sim::kStop}));
}

TEST(LiftingTest, SubgoalIds) {
  EXPECT_EQ(kNumSubgoals, 64);
  EXPECT_EQ(SubgoalName(kExitRoomId), "exit-room");
  EXPECT_EQ(SubgoalName(kAnswerId), "answer");
  EXPECT_EQ(SubgoalTask(kExitRoomId), Task::kExitRoom);
  EXPECT_EQ(SubgoalTask(kAnswerId), Task::kAnswer);
  EXPECT_EQ(SubgoalArgument(kExitRoomId), -1);
  EXPECT_EQ(SubgoalArgument(kAnswerId), -1);
  std::set<std::string> names;
  for (int id = 0; id < kNumSubgoals; ++id) {
    const std::string name = SubgoalName(id);
    names.insert(name);
    EXPECT_EQ(ParseSubgoal(name), id) << name;
  }
  EXPECT_EQ(names.size(), 64u);
  int objects = 0, rooms = 0;
  for (int t = 0; t < sim::kNumObjectTypes; ++t) {
    const int id = FindObjectId(t);
    EXPECT_EQ(SubgoalTask(id), Task::kFindObject);
    EXPECT_EQ(SubgoalArgument(id), t);
    EXPECT_EQ(SubgoalName(id), "find-object[" + sim::ObjectCatalog()[t].name + "]");
    ++objects;
  }
  for (int r = 0; r < sim::kNumRoomTypes; ++r) {
    const int id = FindRoomId(static_cast<RoomType>(r));
    EXPECT_EQ(SubgoalTask(id), Task::kFindRoom);
    EXPECT_EQ(SubgoalArgument(id), r);
    EXPECT_EQ(SubgoalName(id), std::string("find-room[") +
                                   sim::RoomTypeName(static_cast<RoomType>(r)) + "]");
    ++rooms;
  }
  EXPECT_EQ(2 + objects + rooms, kNumSubgoals);
  EXPECT_EQ(SubgoalName(FindObject("sofa")), "find-object[sofa]");
  EXPECT_EQ(SubgoalName(FindRoomId(RoomType::kKitchen)), "find-room[kitchen]");
  EXPECT_EQ(FindObjectId(0), 2);
  EXPECT_EQ(FindRoomId(RoomType::kLivingRoom), 52);
  EXPECT_EQ(FindRoomId(RoomType::kLaundryRoom), 63);
  EXPECT_STREQ(TaskName(Task::kFindRoom), "find-room");
  for (const char* bad : {"", "exit_room", "find-object[zebra]", "find-room[]",
                          "find-room[kitchen", "answer "})
    EXPECT_EQ(ParseSubgoal(bad), -1) << bad;
  EXPECT_THROW(SubgoalTask(64), InternalError);
  EXPECT_THROW(SubgoalTask(-1), InternalError);
  EXPECT_THROW(FindObjectId(sim::kNumObjectTypes), InternalError);
}

}  // namespace
}  // namespace nmc::expert
