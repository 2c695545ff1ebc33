// DAgger's planner teacher (train/dagger.h): the expert's choice from any
// state the agent reaches, by A* on the simulator's own dynamics
// (expert/planner.h) from the agent's pose, where task::IdealAction and
// task::LookaheadAction only look one move ahead. One search per state
// would cost 1-5 ms; PlanFollower reuses a plan while the agent stays on
// it. LibTorch-free.
#ifndef NMC_TASK_TEACHER_H_
#define NMC_TASK_TEACHER_H_

#include <functional>

#include "nmc/eqa/dataset.h"
#include "nmc/expert/planner.h"
#include "nmc/sim/nav.h"
#include "nmc/task/subgoal_task.h"

namespace nmc::task {

// The planner's action along a stream of poses: a pose that is where the
// current plan goes next takes the plan's next action; any other pose is
// planned from anew. Not thread-safe: one per episode being labelled.
class PlanFollower {
 public:
  // Plans from a pose into *path (expert::ExpertPath: ends in stop);
  // false if no path is found.
  using Planner = std::function<bool(const sim::Pose&, expert::ExpertPath*)>;
  explicit PlanFollower(Planner plan) : plan_(std::move(plan)) {}
  // The plan's action at `pose` (stop at the goal); -1 if no plan from it
  // is found.
  int Action(const sim::Pose& pose);
  int64_t searches() const { return searches_; }

 private:
  bool Locate(const sim::Pose& pose);  // next_ at `pose` on path_, planning if needed
  Planner plan_;
  expert::ExpertPath path_;
  int next_ = -1;  // index of the pose in path_ the agent is expected at
  int64_t searches_ = 0;
};

// A* from `pose` to where stopping succeeds for `target` (SubgoalTarget::
// Success), the heuristic its own field (expert::PlanToRegion). The field
// is the success region's own for find-room, reaches 0 within
// kDoorZoneM of the door for exit-room and the object's region for
// find-object, so the heuristic's slack is that task's success distance.
bool PlanToSubgoal(const SubgoalTarget& target, const expert::PlannerConfig& config,
                   const sim::Pose& pose, expert::ExpertPath* path);

// Where a question can be answered from, as a goal any pose can plan to:
// within kFindObjectSuccessM of the target object's footprint, in its room
// (where NMC's find-object succeeds), and with `facing`, facing it (the
// object's centre within half the field of view of the heading; occlusion
// is not checked). The dataset's expert path ends at one pose that also
// passed a render test; relabelling needs a region the agent can reach
// from anywhere and stop in (a 0.3 m disc at the expert's one heading
// taught PACMAN never to stop). NMC's master answers after find-object
// succeeds, which does not ask for a heading, so its goal must not either
// (with `facing` its answer label never came where find-object stops, and
// it stopped answering); PACMAN turns itself, and faces the object.
class QuestionGoal {
 public:
  QuestionGoal(const sim::NavMap& nav, const eqa::QuestionRecord& record, bool facing);
  bool Reached(const sim::Pose& pose) const;
  // A* from `pose` into the region (expert::PlanToRegion on EQA's connMap
  // to the object); false if no path is found.
  bool Plan(const sim::Pose& pose, const expert::PlannerConfig& config,
            expert::ExpertPath* path) const;
  const sim::NavMap& nav() const { return *nav_; }
  const eqa::QuestionRecord& record() const { return *record_; }

 private:
  const sim::NavMap* nav_;
  const eqa::QuestionRecord* record_;
  bool facing_;
  sim::DistanceField field_;
};

// The master's expert subgoal at `pose`: the first subgoal of the lifted
// plan (expert::LiftPath) of the planner's path from there to the
// question's goal; answer at the goal (the path is a stop alone); -1
// where no path is found. The lifting sees only the path from `pose`, so
// exit-room's "came in by one door" rule does not know how the agent
// entered the room.
int MasterExpertSubgoal(const QuestionGoal& goal, const expert::PlannerConfig& config,
                        const sim::Pose& pose);

}  // namespace nmc::task

#endif  // NMC_TASK_TEACHER_H_
