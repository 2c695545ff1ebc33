// Unit tests of the Gymnasium-style task environments: a hand-made
// exit-room task (reward, terminated / truncated, success), bad input, and
// the vector environment against single environments stepped one by one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <memory>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/expert/lifting.h"
#include "nmc/sim/test_houses.h"
#include "nmc/task/task_env.h"

namespace nmc::task {
namespace {

constexpr int kEast = 0;  // heading +x

// TwoRooms: living room 0 {0,0,4,3}, kitchen 1 {4,0,8,3}, door on x = 4,
// z in [1, 2]. Exit the living room from (3.0, 1.5) facing the door.
std::shared_ptr<const TaskSet> ExitRoomSet(int spawn_room = -1) {
  SubgoalGoal g;
  g.subgoal = expert::kExitRoomId;
  g.start_room = 0;
  return GoalTaskSet(sim::testing::TwoRooms(), sim::AgentConfig{}, TaskKind::kExitRoom, {g},
                     {{3.0, 1.5, kEast}}, {spawn_room});
}

TEST(TaskEnvTest, ExitRoomPaysProgressAndSucceedsOnStopBeyondTheDoor) {
  TaskEnv env(ExitRoomSet(), TaskEnvConfig());
  env.Seed(1);
  env.Reset();
  const double d0 = env.distance();
  TaskStepResult r = env.Step(sim::kForward);
  EXPECT_GT(r.reward, 0);  // closer to the far side of the door
  EXPECT_LT(env.distance(), d0);
  EXPECT_FALSE(r.terminated || r.truncated);
  for (int i = 0; i < 3; ++i) r = env.Step(sim::kForward);
  EXPECT_GT(env.pose().x, 4.0);  // through the door into the kitchen
  r = env.Step(sim::kStop);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(r.success);
  EXPECT_GE(r.reward, 1.0);
  EXPECT_FALSE(env.running());
  EXPECT_THROW(env.Step(sim::kForward), InputError);  // ended: reset first
}

TEST(TaskEnvTest, TruncatesAtTheActionCapWithoutSuccess) {
  TaskEnvConfig c;
  c.max_actions = 3;
  TaskEnv env(ExitRoomSet(), c);
  env.Reset(0);
  TaskStepResult r;
  for (int i = 0; i < 3; ++i) r = env.Step(sim::kTurnLeft);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated || r.success);
}

TEST(TaskEnvTest, RejectsBadInput) {
  TaskEnv env(ExitRoomSet(), TaskEnvConfig());
  EXPECT_THROW(env.Step(0), InputError);  // never reset
  EXPECT_THROW(env.Reset(1), InputError);  // one episode only
  env.Reset();
  EXPECT_THROW(env.Step(4), InputError);
  EXPECT_THROW(env.Step(-1), InputError);
  SubgoalGoal g;
  g.subgoal = expert::kExitRoomId;
  g.start_room = 0;
  // A spawn inside a wall, a find-room goal under exit-room, a missing room.
  EXPECT_THROW(GoalTaskSet(sim::testing::TwoRooms(), {}, TaskKind::kExitRoom, {g},
                           {{4.0, 0.0, 0}}),
               InputError);
  SubgoalGoal f = g;
  f.subgoal = expert::FindRoomId(sim::RoomType::kKitchen);
  EXPECT_THROW(GoalTaskSet(sim::testing::TwoRooms(), {}, TaskKind::kExitRoom, {f},
                           {{3.0, 1.5, 0}}),
               InputError);
  g.start_room = 7;
  EXPECT_THROW(GoalTaskSet(sim::testing::TwoRooms(), {}, TaskKind::kExitRoom, {g},
                           {{3.0, 1.5, 0}}),
               InputError);
  EXPECT_THROW(ParseTaskKind("exit", "task"), InputError);
}

// TaskEnvConfig's field table checks what a TaskEnv is given.
TEST(TaskEnvTest, ConfigOutsideItsFieldTableIsRefused) {
  const auto ExpectInputError = [](const std::function<void()>& f, const std::vector<std::string>& parts) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  };
  TaskEnvConfig c;
  c.max_actions = -1;
  ExpectInputError([&] { TaskEnv(ExitRoomSet(), c); }, {"max_actions"});
  c = TaskEnvConfig();
  c.outputs = 0;
  ExpectInputError([&] { TaskEnv(ExitRoomSet(), c); }, {"outputs"});
  c = TaskEnvConfig();
  c.rewards.success = std::nan("");
  ExpectInputError([&] { TaskEnv(ExitRoomSet(), c); }, {"rewards.success"});
}

TEST(TaskEnvTest, VectorEnvEqualsSingleEnvsSteppedOneByOne) {
  const auto set = ExitRoomSet(/*spawn_room=*/0);  // random spawns: seeds matter
  TaskEnvConfig c;
  c.max_actions = 6;  // episodes end inside the run, so autoreset is exercised
  const int n = 5, steps = 20;
  VectorTaskEnv vec(set, n, c, 2);
  const int px = vec.image_size() * vec.image_size();
  std::vector<uint8_t> rgb(n * px * 3);
  std::vector<float> depth(n * px);
  std::vector<double> reward(n);
  std::vector<uint8_t> term(n), trunc(n);
  VectorBuffers out;
  out.rgb = rgb.data();
  out.depth = depth.data();
  out.reward = reward.data();
  out.terminated = term.data();
  out.truncated = trunc.data();
  vec.Reset(9, out);

  std::vector<TaskEnv> single;
  for (int i = 0; i < n; ++i) {
    single.emplace_back(set, c);
    single[i].Seed(DeriveSeed(9, i));
    single[i].Reset();
  }
  Rng rng(4);
  int ended = 0;
  render::Frame f;
  for (int t = 0; t < steps; ++t) {
    std::vector<int> a(n);
    for (int& x : a) x = rng.UniformInt(0, 3);
    vec.Step(a.data(), out);
    for (int i = 0; i < n; ++i) {
      TaskStepResult r;
      if (single[i].running())
        r = single[i].Step(a[i]);
      else
        single[i].Reset();
      ended += r.terminated || r.truncated;
      EXPECT_EQ(reward[i], r.reward) << "env " << i << " step " << t;
      EXPECT_EQ(term[i], r.terminated);
      EXPECT_EQ(trunc[i], r.truncated);
      single[i].Render(&f);
      EXPECT_EQ(0, std::memcmp(f.rgb.data(), rgb.data() + i * px * 3, px * 3));
      EXPECT_EQ(0, std::memcmp(f.depth.data(), depth.data() + i * px, px * sizeof(float)));
    }
  }
  EXPECT_GT(ended, 0);
  std::vector<int> bad(n, 0);
  bad[2] = 9;
  EXPECT_THROW(vec.Step(bad.data(), out), InputError);
}

}  // namespace
}  // namespace nmc::task
