#include "nmc/expert/lifting.h"

#include "nmc/core/check.h"

namespace nmc::expert {

const EnumNames<Task>& TaskNames() {
  static const EnumNames<Task> names = {{Task::kExitRoom, "exit-room"},
                                        {Task::kFindRoom, "find-room"},
                                        {Task::kFindObject, "find-object"},
                                        {Task::kAnswer, "answer"}};
  return names;
}

const char* TaskName(Task t) { return TaskNames().Name(t); }

int FindObjectId(int object_type) {
  NMC_CHECK(object_type >= 0 && object_type < sim::kNumObjectTypes);
  return 2 + object_type;
}

int FindRoomId(sim::RoomType room_type) {
  const int r = static_cast<int>(room_type);
  NMC_CHECK(r >= 0 && r < sim::kNumRoomTypes);
  return 2 + sim::kNumObjectTypes + r;
}

Task SubgoalTask(int id) {
  NMC_CHECK(id >= 0 && id < kNumSubgoals);
  if (id == kExitRoomId) return Task::kExitRoom;
  if (id == kAnswerId) return Task::kAnswer;
  return id < 2 + sim::kNumObjectTypes ? Task::kFindObject : Task::kFindRoom;
}

int SubgoalArgument(int id) {
  switch (SubgoalTask(id)) {
    case Task::kFindObject: return id - 2;
    case Task::kFindRoom: return id - 2 - sim::kNumObjectTypes;
    default: return -1;
  }
}

std::string SubgoalName(int id) {
  const Task t = SubgoalTask(id);
  std::string s = TaskName(t);
  if (t == Task::kFindObject)
    s += "[" + sim::ObjectCatalog()[SubgoalArgument(id)].name + "]";
  else if (t == Task::kFindRoom)
    s += std::string("[") +
         sim::RoomTypeName(static_cast<sim::RoomType>(SubgoalArgument(id))) + "]";
  return s;
}

int ParseSubgoal(const std::string& name) {
  for (int id = 0; id < kNumSubgoals; ++id)
    if (SubgoalName(id) == name) return id;
  return -1;
}

std::vector<int> Plan::Subgoals() const {
  std::vector<int> out;
  for (const PlanStep& s : steps) out.push_back(s.subgoal);
  return out;
}

Plan LiftPath(const sim::House& house, const ExpertPath& path,
              int target_object) {
  NMC_CHECK(!path.poses.empty());
  NMC_CHECK(target_object >= 0 &&
            target_object < static_cast<int>(house.objects.size()));
  const int target_room = house.objects[target_object].room;
  // Room runs along the path. A pose outside every cell (never expected on
  // a free path) keeps the previous room.
  struct Run {
    int room;
    int start;
  };
  std::vector<Run> runs;
  for (int i = 0; i < static_cast<int>(path.poses.size()); ++i) {
    int room = house.RoomAt(path.poses[i].x, path.poses[i].z);
    if (room < 0) room = runs.empty() ? -1 : runs.back().room;
    if (runs.empty() || runs.back().room != room) runs.push_back({room, i});
  }
  const int last = static_cast<int>(path.poses.size()) - 1;
  Plan plan;
  for (size_t k = 0; k < runs.size(); ++k) {
    const Run& run = runs[k];
    const bool final_run = k + 1 == runs.size();
    if (final_run || run.room == target_room) {
      // Rule 1: find-object only in the room that holds the target. A path
      // that enters the target room and leaves again (never expected of a
      // shortest path) is labelled by the room-transition rule instead.
      if (final_run) {
        plan.steps.push_back({FindObjectId(house.objects[target_object].type),
                              run.start, last});
        break;
      }
    }
    const int end = runs[k + 1].start;
    const int doors = static_cast<int>(house.DoorsOf(run.room).size());
    const int ways_on = doors - (k > 0 ? 1 : 0);
    if (ways_on == 1) {
      plan.steps.push_back({kExitRoomId, run.start, end});
    } else {
      const int next = runs[k + 1].room;
      plan.steps.push_back({FindRoomId(house.rooms[next].type), run.start, end});
    }
  }
  plan.steps.push_back({kAnswerId, last, last});
  return plan;
}

std::vector<SubTrajectory> SubTrajectories(const ExpertPath& path,
                                           const Plan& plan) {
  std::vector<SubTrajectory> out;
  for (const PlanStep& s : plan.steps) {
    if (SubgoalTask(s.subgoal) == Task::kAnswer) continue;
    SubTrajectory t;
    t.subgoal = s.subgoal;
    for (int i = s.start; i <= s.end; ++i) t.poses.push_back(path.poses[i]);
    for (int i = s.start; i < s.end; ++i) t.actions.push_back(path.actions[i]);
    t.actions.push_back(sim::kStop);
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace nmc::expert
