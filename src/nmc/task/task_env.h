// Task environments with Gymnasium's conventions, for the Python module
// (python/) and any C++ caller that wants one object per task: reset to an
// episode, step an action, get reward, terminated, truncated, and render
// the first-person view. They step the same SubgoalEpisode / EqaEpisode as
// training and evaluation, so reward and success mean one thing
// everywhere. LibTorch-free.
//
// Actions: the sub-policy tasks use the simulator's four (forward,
// turn-left, turn-right, stop). EQA answers through its actions: 0-2 move,
// and 3 + a stops and answers answer a of the dataset's answer set (paid
// RewardConfig::success if right), so an EQA action space has 3 + answers
// actions.
#ifndef NMC_TASK_TASK_ENV_H_
#define NMC_TASK_TASK_ENV_H_

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "nmc/core/rng.h"
#include "nmc/core/thread_pool.h"
#include "nmc/env/env.h"
#include "nmc/eqa/dataset.h"
#include "nmc/task/eqa_task.h"
#include "nmc/task/subgoal_task.h"

namespace nmc::task {

enum class TaskKind : int { kEqa = 0, kExitRoom, kFindRoom, kFindObject };
// "eqa", "exit-room", "find-room", "find-object".
const EnumNames<TaskKind>& TaskKindNames();
const char* TaskKindName(TaskKind k);
// Parses a TaskKindName; throws InputError naming `field` otherwise.
TaskKind ParseTaskKind(const std::string& name, const std::string& field);

// Where episodes start.
enum class SpawnMode : int {
  // EQA: the question's T-k spawns (one episode per question and k);
  // sub-policies: the first pose of the plan step on the expert path.
  kExpert = 0,
  // Sub-policies only: a free pose drawn uniformly in the plan step's start
  // room at every reset (the paper's protocol for Fig. 3).
  kSuitableRoom,
};
const EnumNames<SpawnMode>& SpawnModeNames();  // "expert", "suitable-room"
const char* SpawnModeName(SpawnMode m);
SpawnMode ParseSpawnMode(const std::string& name, const std::string& field);

// One episode a task environment can reset to.
struct TaskEpisode {
  int world = 0;        // index into TaskSet::worlds
  sim::Pose spawn;      // the start pose, unless spawn_room >= 0
  int spawn_room = -1;  // >= 0: a free pose in this room, drawn at each reset
  int question = -1;    // index into TaskSet::dataset->questions, or -1
  int k = 0;            // EQA: the spawn's T-k (0 for sub-policy tasks)
  int subgoal = -1;     // sub-policy tasks: the subgoal id (expert/lifting.h)
  SubgoalGoal goal;     // sub-policy tasks
  int answer = -1;          // EQA: index of the right answer
  std::vector<int> tokens;  // EQA: the encoded question (<START> ... <END>)
};

// What task environments share, thread-safe: the houses' worlds, the
// episodes to draw from, and their targets' distance fields, built on
// first use (about 10 ms each, so a paper-scale set does not build
// thousands up front) and then shared.
struct TaskSet {
  TaskKind kind = TaskKind::kEqa;
  std::vector<std::shared_ptr<const env::HouseWorld>> worlds;
  std::shared_ptr<const eqa::Dataset> dataset;  // null for hand-made sets
  std::vector<TaskEpisode> episodes;
  int num_answers = 0;  // EQA: the dataset's answer set size
  int max_tokens = 0;   // EQA: the longest encoded question
  // Actions of this task: 4, or 3 + num_answers for EQA.
  int NumActions() const;
  // The target of a sub-policy episode / the distance of an EQA one.
  std::shared_ptr<const SubgoalTarget> TargetOf(const TaskEpisode& e) const;
  std::shared_ptr<const TargetDistance> DistanceOf(const TaskEpisode& e) const;
  // Builds the fields of every episode now (up to the caches' capacity), on
  // `num_threads` threads (<= 0: every core), so that resets do not stall
  // on first use. Returns the number of episodes whose field is cached.
  int Prepare(int num_threads = 0) const;

  // Fields kept at most (each is a float per grid cell: about 0.4 MB for a
  // 15 m x 15 m house); the cache is cleared when it would grow beyond.
  static constexpr size_t kMaxCachedFields = 2048;

 private:
  mutable TargetCache targets_{kMaxCachedFields};
  mutable std::mutex mu_;
  mutable std::map<int, std::shared_ptr<const TargetDistance>> distances_;  // by question
};

// Episodes of `kind` over the questions of `split` in `data`. Frames are
// rendered at image_size pixels (0: the dataset's agent config). Throws
// InputError if the split holds no episode of the task.
std::shared_ptr<const TaskSet> DatasetTaskSet(std::shared_ptr<const eqa::Dataset> data,
                                              eqa::Split split, TaskKind kind,
                                              SpawnMode spawns, int image_size = 0);

// A sub-policy task set on one (e.g. hand-made) house: one episode per
// goal, each starting at the matching spawn, or, where spawn_rooms[i] >= 0,
// anywhere in that room. Throws InputError for EQA, for a goal whose subgoal
// does not match `kind`, for a goal without a reachable target, or for a
// spawn that is not free.
std::shared_ptr<const TaskSet> GoalTaskSet(sim::House house, const sim::AgentConfig& agent,
                                           TaskKind kind, const std::vector<SubgoalGoal>& goals,
                                           const std::vector<sim::Pose>& spawns,
                                           const std::vector<int>& spawn_rooms = {});

struct TaskEnvConfig {
  int outputs = render::kRgb | render::kDepth | render::kSemantic;  // frames rendered
  RewardConfig rewards;
  int max_actions = 0;  // movement actions per episode; 0: the task's (EQA 100, else 50)
};
// Its fields: outputs a mask of render::Output in [1, 15], max_actions in
// [0, 100000] (TaskEnv's constructor checks a config against it).
const FieldTable<TaskEnvConfig>& TaskEnvConfigFields();

// What one step did.
struct TaskStepResult {
  double reward = 0;
  bool terminated = false;  // stopped (EQA: answered)
  bool truncated = false;   // the action cap was reached
  bool collided = false;
  bool success = false;     // sub-policies: the task's success; EQA: the answer was right
  int answer = -1;          // EQA: the answer given, when terminated
};

// One agent in one task. Not thread-safe; many TaskEnvs may share a set.
class TaskEnv {
 public:
  TaskEnv(std::shared_ptr<const TaskSet> set, const TaskEnvConfig& config);
  // Reseeds the environment's random stream (Gymnasium's reset(seed=...)).
  void Seed(uint64_t seed) { rng_ = Rng(seed); }
  // Starts episode `episode` of the set, or one drawn from the stream if
  // -1. Throws InputError if `episode` is out of range.
  void Reset(int episode = -1);
  // Applies `action`. Throws InputError if the action is out of range or
  // no episode is running (never reset, or ended).
  TaskStepResult Step(int action);
  // Renders the current view into `frame` (the config's outputs).
  void Render(render::Frame* frame) const;

  const TaskSet& set() const { return *set_; }
  const TaskEnvConfig& config() const { return config_; }
  bool running() const { return running_; }
  int episode() const { return episode_; }  // -1 before the first reset
  const sim::Pose& pose() const;
  int actions() const;      // movement actions taken in this episode
  double distance() const;  // metres to the task's target now

 private:
  std::shared_ptr<const TaskSet> set_;
  TaskEnvConfig config_;
  Rng rng_{0};
  int episode_ = -1;
  bool running_ = false;
  SubgoalEpisode subgoal_;
  EqaEpisode eqa_;
};

// Output buffers of a VectorTaskEnv step, owned by the caller; a null
// pointer skips that output. Frames are n x H x W (x 3 for RGB), row-major.
struct VectorBuffers {
  uint8_t* rgb = nullptr;
  float* depth = nullptr;
  uint8_t* semantic = nullptr;
  uint16_t* instance = nullptr;
  double* reward = nullptr;
  uint8_t* terminated = nullptr;
  uint8_t* truncated = nullptr;
  uint8_t* success = nullptr;
  uint8_t* collided = nullptr;
  int32_t* episode = nullptr;  // the episode each env is in after the step
  double* distance_m = nullptr;  // geodesic distance to the target after the step
  int32_t* answer = nullptr;     // EQA: the answer given (-1: none)
  int32_t* tokens = nullptr;   // EQA: n x max_tokens, <NULL>-padded
  int32_t* subgoal = nullptr;  // sub-policy tasks: the subgoal id
};

// n task environments stepped together across a thread pool, with
// Gymnasium's next-step autoreset: the step after an episode ends resets
// that environment (reward 0, terminated and truncated false) and returns
// its first observation.
class VectorTaskEnv {
 public:
  // `num_threads` <= 0: one per core.
  VectorTaskEnv(std::shared_ptr<const TaskSet> set, int n, const TaskEnvConfig& config,
                int num_threads = 0);
  int size() const { return static_cast<int>(envs_.size()); }
  int image_size() const;
  TaskEnv& env(int i) { return envs_[i]; }
  // Seeds env i with DeriveSeed(seed, i), resets every env and writes the
  // first observations (rewards and flags zero).
  void Reset(uint64_t seed, const VectorBuffers& out);
  // Steps env i with actions[i] (or resets it if its episode had ended)
  // and writes the outcome. Throws InputError for an out-of-range action,
  // before any env moves.
  void Step(const int* actions, const VectorBuffers& out);

 private:
  void Write(int i, const TaskStepResult& r, render::Frame* frame, const VectorBuffers& out);
  std::vector<TaskEnv> envs_;
  std::vector<render::Frame> frames_;  // one per pool thread
  ThreadPool pool_;
};

}  // namespace nmc::task

#endif  // NMC_TASK_TASK_ENV_H_
