// Lifting expert paths into subgoal plans (paper sec. 3.2): the path is
// split where it crosses from one room to the next and each piece labelled
// exit-room, find-room[type] or find-object[type]; the plan ends in answer.
#ifndef NMC_EXPERT_LIFTING_H_
#define NMC_EXPERT_LIFTING_H_

#include <string>
#include <vector>

#include "nmc/core/settings.h"
#include "nmc/expert/planner.h"
#include "nmc/sim/catalog.h"
#include "nmc/sim/house.h"

namespace nmc::expert {

enum class Task : int { kExitRoom = 0, kFindRoom, kFindObject, kAnswer };
inline constexpr int kNumTasks = 4;
// "exit-room", "find-room", "find-object", "answer".
const EnumNames<Task>& TaskNames();
const char* TaskName(Task t);

// The 64 subgoals: 0 exit-room, 1 answer, 2..51 find-object[object type],
// 52..63 find-room[room type].
inline constexpr int kNumSubgoals = 2 + sim::kNumObjectTypes + sim::kNumRoomTypes;
inline constexpr int kExitRoomId = 0;
inline constexpr int kAnswerId = 1;
int FindObjectId(int object_type);
int FindRoomId(sim::RoomType room_type);
Task SubgoalTask(int id);
// Object type for find-object, room type for find-room, -1 otherwise.
int SubgoalArgument(int id);
// "exit-room", "find-room[kitchen]", "find-object[sofa]", "answer".
std::string SubgoalName(int id);
// Parses a SubgoalName; -1 if it is not one.
int ParseSubgoal(const std::string& name);

// One subgoal of a plan and its span on the expert path: the sub-policy
// acts at poses [start, end) and stops at pose `end`, where the next
// subgoal begins. For answer, start == end == the last pose.
struct PlanStep {
  int subgoal = 0;
  int start = 0;
  int end = 0;
};

struct Plan {
  std::vector<PlanStep> steps;
  std::vector<int> Subgoals() const;
};

// Lifts `path` (ending near object `target_object` of `house`) with the
// paper's two rules: (1) find-object only in the room that holds the
// target; (2) exit-room only when the current room has exactly one way on
// (one door, or two doors and the agent came in by one), otherwise
// find-room[type of the next room].
Plan LiftPath(const sim::House& house, const ExpertPath& path,
              int target_object);

// A sub-policy's demonstration for one plan step: the poses it sees and the
// actions it takes, ending in stop.
struct SubTrajectory {
  int subgoal = 0;
  std::vector<sim::Pose> poses;
  std::vector<int> actions;  // actions.back() == stop
};
std::vector<SubTrajectory> SubTrajectories(const ExpertPath& path,
                                           const Plan& plan);

}  // namespace nmc::expert

#endif  // NMC_EXPERT_LIFTING_H_
