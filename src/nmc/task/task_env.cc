#include "nmc/task/task_env.h"

#include "nmc/env/worlds.h"

#include <algorithm>
#include <cstring>
#include <set>

#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"

namespace nmc::task {

namespace {


// The lifting's task of a sub-policy TaskKind.
expert::Task SubTask(TaskKind k) { return static_cast<expert::Task>(static_cast<int>(k) - 1); }

}  // namespace

const EnumNames<TaskKind>& TaskKindNames() {
  static const EnumNames<TaskKind> names = {{TaskKind::kEqa, "eqa"},
                                            {TaskKind::kExitRoom, "exit-room"},
                                            {TaskKind::kFindRoom, "find-room"},
                                            {TaskKind::kFindObject, "find-object"}};
  return names;
}
const char* TaskKindName(TaskKind k) { return TaskKindNames().Name(k); }

TaskKind ParseTaskKind(const std::string& name, const std::string& field) {
  return TaskKindNames().Parse(name, field, name);
}

const EnumNames<SpawnMode>& SpawnModeNames() {
  static const EnumNames<SpawnMode> names = {{SpawnMode::kExpert, "expert"},
                                             {SpawnMode::kSuitableRoom, "suitable-room"}};
  return names;
}
const char* SpawnModeName(SpawnMode m) { return SpawnModeNames().Name(m); }

SpawnMode ParseSpawnMode(const std::string& name, const std::string& field) {
  return SpawnModeNames().Parse(name, field, name);
}

int TaskSet::NumActions() const {
  return kind == TaskKind::kEqa ? 3 + num_answers : sim::kNumActions;
}

std::shared_ptr<const SubgoalTarget> TaskSet::TargetOf(const TaskEpisode& e) const {
  NMC_CHECK(kind != TaskKind::kEqa);
  return targets_.Get(worlds[e.world]->nav(), e.goal);
}

std::shared_ptr<const TargetDistance> TaskSet::DistanceOf(const TaskEpisode& e) const {
  NMC_CHECK(kind == TaskKind::kEqa && dataset && e.question >= 0);
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = distances_.find(e.question);
    if (it != distances_.end()) return it->second;
  }
  auto d = std::make_shared<const TargetDistance>(worlds[e.world]->nav(),
                                                  dataset->questions[e.question]);
  std::lock_guard<std::mutex> lock(mu_);
  if (distances_.size() >= kMaxCachedFields) distances_.clear();
  return distances_.emplace(e.question, d).first->second;
}

int TaskSet::Prepare(int num_threads) const {
  // One episode per distinct field: EQA's spawns of a question share one,
  // as do plan steps with the same goal.
  std::vector<int> firsts;
  std::set<std::pair<int, SubgoalGoal>> goals;
  std::set<int> questions;
  for (size_t i = 0; i < episodes.size() && firsts.size() < kMaxCachedFields; ++i) {
    const TaskEpisode& e = episodes[i];
    const bool fresh = kind == TaskKind::kEqa ? questions.insert(e.question).second
                                              : goals.insert({e.world, e.goal}).second;
    if (fresh) firsts.push_back(static_cast<int>(i));
  }
  ThreadPool pool(num_threads);
  pool.ParallelFor(static_cast<int>(firsts.size()), [&](int k, int) {
    const TaskEpisode& e = episodes[firsts[k]];
    if (kind == TaskKind::kEqa)
      DistanceOf(e);
    else
      TargetOf(e);
  });
  return static_cast<int>(firsts.size());
}

std::shared_ptr<const TaskSet> DatasetTaskSet(std::shared_ptr<const eqa::Dataset> data,
                                              eqa::Split split, TaskKind kind,
                                              SpawnMode spawns, int image_size) {
  NMC_CHECK(data);
  if (kind == TaskKind::kEqa && spawns != SpawnMode::kExpert)
    ThrowInputError("spawns", SpawnModeName(spawns),
                    "EQA episodes start at the questions' T-k spawns: use expert");
  auto set = std::make_shared<TaskSet>();
  set->kind = kind;
  set->dataset = data;
  set->num_answers = data->answers.size();
  std::map<std::string, int> world_of;
  for (size_t q = 0; q < data->questions.size(); ++q) {
    const eqa::QuestionRecord& r = data->questions[q];
    if (data->SplitOf(r.question) != split) continue;
    auto it = world_of.find(r.question.house);
    if (it == world_of.end()) {
      it = world_of.emplace(r.question.house, static_cast<int>(set->worlds.size())).first;
      set->worlds.push_back(env::MakeWorld(data->HouseOf(r.question), data->config.agent, image_size));
    }
    TaskEpisode e;
    e.world = it->second;
    e.question = static_cast<int>(q);
    if (kind == TaskKind::kEqa) {
      e.answer = data->answers.Id(r.question.answer);
      e.tokens = data->vocab.Encode(r.question.text);
      set->max_tokens = std::max(set->max_tokens, static_cast<int>(e.tokens.size()));
      for (const eqa::SpawnPoint& s : r.spawns) {
        e.spawn = s.pose;
        e.k = s.k;
        set->episodes.push_back(e);
      }
      continue;
    }
    const sim::House& house = set->worlds[e.world]->house();
    for (const expert::PlanStep& st : r.plan.steps) {
      if (st.subgoal == expert::kAnswerId || expert::SubgoalTask(st.subgoal) != SubTask(kind))
        continue;
      e.subgoal = st.subgoal;
      e.goal = GoalOfPlanStep(house, r, st);
      e.spawn = r.path.poses[st.start];
      e.spawn_room = spawns == SpawnMode::kSuitableRoom ? e.goal.start_room : -1;
      set->episodes.push_back(e);
    }
  }
  if (set->episodes.empty())
    ThrowInputError("split", eqa::SplitName(split),
                    std::string("the dataset has no ") + TaskKindName(kind) + " episode here");
  return set;
}

std::shared_ptr<const TaskSet> GoalTaskSet(sim::House house, const sim::AgentConfig& agent,
                                           TaskKind kind, const std::vector<SubgoalGoal>& goals,
                                           const std::vector<sim::Pose>& spawns,
                                           const std::vector<int>& spawn_rooms) {
  if (kind == TaskKind::kEqa)
    ThrowInputError("task", "eqa", "EQA episodes come from a dataset's questions");
  if (goals.empty()) ThrowInputError("goals", "[]", "give at least one goal");
  if (spawns.size() != goals.size())
    ThrowInputError("spawns", std::to_string(spawns.size()), "give one spawn per goal");
  if (!spawn_rooms.empty() && spawn_rooms.size() != goals.size())
    ThrowInputError("spawn_rooms", std::to_string(spawn_rooms.size()),
                    "give one room per goal, or none");
  sim::ValidateHouse(house, "house");
  auto set = std::make_shared<TaskSet>();
  set->kind = kind;
  set->worlds.push_back(env::MakeWorld(std::move(house), agent, 0));
  const env::HouseWorld& world = *set->worlds[0];
  const int rooms = static_cast<int>(world.house().rooms.size());
  for (size_t i = 0; i < goals.size(); ++i) {
    const std::string field = "goals[" + std::to_string(i) + "]";
    TaskEpisode e;
    e.goal = goals[i];
    e.subgoal = goals[i].subgoal;
    if (e.subgoal < 0 || e.subgoal >= expert::kNumSubgoals || e.subgoal == expert::kAnswerId ||
        expert::SubgoalTask(e.subgoal) != SubTask(kind))
      ThrowInputError(field, std::to_string(e.subgoal),
                      std::string("not a subgoal of the ") + TaskKindName(kind) + " task");
    if (e.goal.start_room < 0 || e.goal.start_room >= rooms)
      ThrowInputError(field + ".start_room", std::to_string(e.goal.start_room),
                      "no such room in the house");
    const sim::House& h = world.house();
    if (e.goal.exit_room < -1 || e.goal.exit_room >= rooms || e.goal.exit_room == e.goal.start_room)
      ThrowInputError(field + ".exit_room", std::to_string(e.goal.exit_room),
                      "expected -1 or another room of the house");
    if (e.goal.exit_door < -1 || e.goal.exit_door >= static_cast<int>(h.doors.size()))
      ThrowInputError(field + ".exit_door", std::to_string(e.goal.exit_door),
                      "expected -1 or a door of the house");
    if (e.goal.exit_door >= 0) {
      const sim::Door& d = h.doors[e.goal.exit_door];
      const int other = d.room_a == e.goal.start_room ? d.room_b
                        : d.room_b == e.goal.start_room ? d.room_a : -2;
      if (other == -2 || (e.goal.exit_room >= 0 && other != e.goal.exit_room))
        ThrowInputError(field + ".exit_door", std::to_string(e.goal.exit_door),
                        "the door does not join start_room (and exit_room)");
    }
    if ((e.goal.exit_room >= 0 || e.goal.exit_door >= 0) && e.subgoal != expert::kExitRoomId)
      ThrowInputError(field, expert::SubgoalName(e.subgoal), "exit_room / exit_door are for exit-room");
    if (e.goal.object != -1) {
      const int o = e.goal.object;
      if (e.subgoal == expert::kExitRoomId || expert::SubgoalTask(e.subgoal) != expert::Task::kFindObject ||
          o < 0 || o >= static_cast<int>(h.objects.size()) || h.objects[o].room != e.goal.start_room ||
          h.objects[o].type != expert::SubgoalArgument(e.subgoal))
        ThrowInputError(field + ".object", std::to_string(o),
                        "expected -1 or, for find-object, an object of that type in start_room");
    }
    e.spawn = spawns[i];
    e.spawn_room = spawn_rooms.empty() ? -1 : spawn_rooms[i];
    if (e.spawn_room >= rooms)
      ThrowInputError("spawn_rooms[" + std::to_string(i) + "]", std::to_string(e.spawn_room),
                      "no such room in the house");
    if (e.spawn_room < 0 && (e.spawn.heading < 0 ||
                             e.spawn.heading >= agent.num_headings ||
                             !world.nav().IsFree(e.spawn.x, e.spawn.z)))
      ThrowInputError("spawns[" + std::to_string(i) + "]",
                      std::to_string(e.spawn.x) + ", " + std::to_string(e.spawn.z),
                      "not a free pose with a heading in [0, num_headings)");
    if (e.spawn_room >= 0 && world.nav().CellsInRoom(e.spawn_room).empty())
      ThrowInputError("spawn_rooms[" + std::to_string(i) + "]", std::to_string(e.spawn_room),
                      "the room has no free cell");
    try {
      set->TargetOf(e);  // builds and caches the target, or fails here
    } catch (const InputError& err) {
      ThrowInputError(field, expert::SubgoalName(e.subgoal), err.what());
    }
    set->episodes.push_back(e);
  }
  return set;
}

const FieldTable<TaskEnvConfig>& TaskEnvConfigFields() {
  using C = TaskEnvConfig;
  static const FieldTable<C> t =
      FieldTable<C>("TaskEnvConfig", "environment setting")
          .Int("outputs", &C::outputs, 1, render::kAllOutputs,
               "frames rendered: a sum of rgb 1, depth 2, semantic 4, instance 8")
          .Section("rewards", &C::rewards, RewardConfigFields(), "the task's rewards")
          .Int("max_actions", &C::max_actions, 0, 100000,
               "movement actions per episode; 0: the task's (EQA 100, else 50)");
  return t;
}

TaskEnv::TaskEnv(std::shared_ptr<const TaskSet> set, const TaskEnvConfig& config)
    : set_(std::move(set)), config_(config) {
  NMC_CHECK(set_ && !set_->episodes.empty());
  TaskEnvConfigFields().Validate(config_, "environment settings");
  if (config_.max_actions == 0)
    config_.max_actions = set_->kind == TaskKind::kEqa ? kEqaMaxActions : kSubgoalMaxActions;
}

void TaskEnv::Reset(int episode) {
  const int n = static_cast<int>(set_->episodes.size());
  if (episode >= n || episode < -1)
    ThrowInputError("episode", std::to_string(episode),
                    "expected -1 or an index below " + std::to_string(n));
  episode_ = episode >= 0 ? episode : rng_.UniformInt(0, n - 1);
  const TaskEpisode& e = set_->episodes[episode_];
  const env::HouseWorld& world = *set_->worlds[e.world];
  const sim::Pose spawn =
      e.spawn_room >= 0 ? RandomPoseInRoom(world.nav(), e.spawn_room, &rng_) : e.spawn;
  if (set_->kind == TaskKind::kEqa) {
    eqa_ = EqaEpisode(world.nav(), set_->DistanceOf(e), config_.rewards, config_.max_actions);
    eqa_.Reset(spawn);
  } else {
    subgoal_ = SubgoalEpisode(set_->TargetOf(e), config_.rewards, config_.max_actions);
    subgoal_.Reset(spawn);
  }
  running_ = true;
}

TaskStepResult TaskEnv::Step(int action) {
  if (!running_)
    ThrowInputError("step", std::to_string(action),
                    episode_ < 0 ? "call reset first" : "the episode has ended: call reset");
  if (action < 0 || action >= set_->NumActions())
    ThrowInputError("action", std::to_string(action),
                    "expected 0.." + std::to_string(set_->NumActions() - 1));
  TaskStepResult r;
  if (set_->kind == TaskKind::kEqa) {
    const bool answers = action >= sim::kStop;
    const TaskStep s = eqa_.Step(answers ? sim::kStop : action);
    r.reward = s.reward;
    r.collided = s.collided;
    if (answers) {
      r.answer = action - sim::kStop;
      r.success = r.answer == set_->episodes[episode_].answer;
      r.reward += eqa_.FinishAnswer(r.success);
      r.terminated = true;
    } else {
      r.truncated = s.done;
    }
  } else {
    const TaskStep s = subgoal_.Step(action);
    r.reward = s.reward;
    r.collided = s.collided;
    r.success = s.success;
    r.terminated = s.done && action == sim::kStop;
    r.truncated = s.done && action != sim::kStop;
  }
  running_ = !(r.terminated || r.truncated);
  return r;
}

const sim::Pose& TaskEnv::pose() const {
  NMC_CHECK(episode_ >= 0);
  return set_->kind == TaskKind::kEqa ? eqa_.pose() : subgoal_.pose();
}

int TaskEnv::actions() const {
  NMC_CHECK(episode_ >= 0);
  return set_->kind == TaskKind::kEqa ? eqa_.actions() : subgoal_.actions();
}

double TaskEnv::distance() const {
  NMC_CHECK(episode_ >= 0);
  return set_->kind == TaskKind::kEqa ? eqa_.distance() : subgoal_.distance();
}

void TaskEnv::Render(render::Frame* frame) const {
  NMC_CHECK(episode_ >= 0);
  const env::HouseWorld& world = *set_->worlds[set_->episodes[episode_].world];
  render::Render(world.scene(), world.CameraAt(pose()), config_.outputs, frame);
}

VectorTaskEnv::VectorTaskEnv(std::shared_ptr<const TaskSet> set, int n,
                             const TaskEnvConfig& config, int num_threads)
    : pool_(num_threads) {
  if (n < 1) ThrowInputError("num_envs", std::to_string(n), "expected at least 1");
  envs_.reserve(n);
  for (int i = 0; i < n; ++i) envs_.emplace_back(set, config);
  frames_.resize(pool_.num_threads());
}

int VectorTaskEnv::image_size() const {
  return envs_[0].set().worlds[0]->config().image_size;
}

void VectorTaskEnv::Write(int i, const TaskStepResult& r, render::Frame* frame,
                          const VectorBuffers& out) {
  TaskEnv& e = envs_[i];
  e.Render(frame);
  const size_t pixels = static_cast<size_t>(frame->width) * frame->height;
  const int outputs = e.config().outputs;
  NMC_CHECK((!out.rgb || (outputs & render::kRgb)) && (!out.depth || (outputs & render::kDepth)) &&
            (!out.semantic || (outputs & render::kSemantic)) &&
            (!out.instance || (outputs & render::kInstance)));
  if (out.rgb) std::memcpy(out.rgb + i * pixels * 3, frame->rgb.data(), pixels * 3);
  if (out.depth) std::memcpy(out.depth + i * pixels, frame->depth.data(), pixels * sizeof(float));
  if (out.semantic) std::memcpy(out.semantic + i * pixels, frame->semantic.data(), pixels);
  if (out.instance)
    std::memcpy(out.instance + i * pixels, frame->instance.data(), pixels * sizeof(uint16_t));
  if (out.reward) out.reward[i] = r.reward;
  if (out.terminated) out.terminated[i] = r.terminated;
  if (out.truncated) out.truncated[i] = r.truncated;
  if (out.success) out.success[i] = r.success;
  if (out.collided) out.collided[i] = r.collided;
  const TaskEpisode& ep = e.set().episodes[e.episode()];
  if (out.episode) out.episode[i] = e.episode();
  if (out.distance_m) out.distance_m[i] = e.distance();
  if (out.answer) out.answer[i] = r.answer;
  if (out.subgoal) out.subgoal[i] = ep.subgoal;
  if (out.tokens) {
    const int L = e.set().max_tokens;
    int32_t* row = out.tokens + static_cast<size_t>(i) * L;
    std::fill(row, row + L, eqa::Vocabulary::kNull);
    std::copy(ep.tokens.begin(), ep.tokens.end(), row);
  }
}

void VectorTaskEnv::Reset(uint64_t seed, const VectorBuffers& out) {
  pool_.ParallelFor(size(), [&](int i, int t) {
    envs_[i].Seed(DeriveSeed(seed, static_cast<uint64_t>(i)));
    envs_[i].Reset();
    Write(i, TaskStepResult(), &frames_[t], out);
  });
}

void VectorTaskEnv::Step(const int* actions, const VectorBuffers& out) {
  const int num_actions = envs_[0].set().NumActions();
  for (int i = 0; i < size(); ++i)
    if (actions[i] < 0 || actions[i] >= num_actions)
      ThrowInputError("actions[" + std::to_string(i) + "]", std::to_string(actions[i]),
                      "expected 0.." + std::to_string(num_actions - 1));
  pool_.ParallelFor(size(), [&](int i, int t) {
    TaskStepResult r;
    if (envs_[i].running())
      r = envs_[i].Step(actions[i]);
    else
      envs_[i].Reset();
    Write(i, r, &frames_[t], out);
  });
}

}  // namespace nmc::task
