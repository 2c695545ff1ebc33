#include "nmc/env/env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "nmc/core/check.h"
#include "nmc/core/rng.h"
#include "nmc/sim/generator.h"
#include "nmc/sim/test_houses.h"

namespace nmc::env {
namespace {

using sim::Pose;

std::shared_ptr<const HouseWorld> TwoRoomsWorld() {
  sim::House h = sim::testing::TwoRooms();
  h.objects.push_back(sim::testing::MakeObject("refrigerator", 1, 7.5, 0.5, 1,
                                               0.8, 1.8, 0.7, /*red*/ 10));
  return std::make_shared<const HouseWorld>(std::move(h), sim::AgentConfig{});
}

TEST(EnvTest, ResetRejectsPosesThatAreNotFree) {
  Env env(TwoRoomsWorld());
  EXPECT_THROW(env.Reset(Pose{4.0, 0.5, 0}), InputError);   // in the wall
  EXPECT_THROW(env.Reset(Pose{0.05, 1.5, 0}), InputError);  // outer wall
  EXPECT_THROW(env.Reset(Pose{-2, 1.5, 0}), InputError);    // outside
  EXPECT_THROW(env.Reset(Pose{7.5, 0.5, 0}), InputError);   // in the fridge
  EXPECT_THROW(env.Reset(Pose{2, 1.5, 40}), InputError);    // bad heading
  EXPECT_THROW(env.Reset(Pose{2, 1.5, -1}), InputError);
  try {
    env.Reset(Pose{4.0, 0.5, 0});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("position"), std::string::npos)
        << e.what();
  }
  const Pose good{2, 1.5, 7};
  EXPECT_NO_THROW(env.Reset(good));
  EXPECT_EQ(env.pose(), good);
  // A failed reset leaves the pose alone.
  EXPECT_THROW(env.Reset(Pose{4.0, 0.5, 0}), InputError);
  EXPECT_EQ(env.pose(), good);
}

// Every rendered pose passes CameraAt: a pose from a trace or Python that
// is not finite or far outside the house is refused before Embree sees it
// (which aborted the process on x = 1e308).
TEST(EnvTest, CameraAtRefusesPosesOutsideTheHouse) {
  const auto w = TwoRoomsWorld();
  EXPECT_NO_THROW(w->CameraAt(Pose{2, 1.5, 0}));
  EXPECT_NO_THROW(w->CameraAt(Pose{-0.5, 1.5, 0}));  // within the margin
  for (const Pose& p : {Pose{1e308, 1, 0}, Pose{1e20, 1, 0}, Pose{std::nan(""), 1, 0},
                        Pose{2, -std::numeric_limits<double>::infinity(), 0}, Pose{-20, 1.5, 0},
                        Pose{2, 1.5, 40}, Pose{2, 1.5, -1}}) {
    try {
      w->CameraAt(p);
      ADD_FAILURE() << "accepted x " << p.x << " z " << p.z << " heading " << p.heading;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("pose"), std::string::npos) << e.what();
    }
  }
}

TEST(EnvTest, StepAndObserve) {
  Env env(TwoRoomsWorld());
  env.Reset(Pose{2, 1.5, 0});
  StepResult r = env.Step(sim::kForward);
  EXPECT_FALSE(r.collided);
  EXPECT_FALSE(r.stopped);
  EXPECT_DOUBLE_EQ(r.pose.x, 2.5);
  EXPECT_EQ(env.pose(), r.pose);
  r = env.Step(sim::kTurnRight);
  EXPECT_EQ(r.pose.heading, 1);
  r = env.Step(sim::kTurnLeft);
  r = env.Step(sim::kTurnLeft);
  EXPECT_EQ(r.pose.heading, 39);
  r = env.Step(sim::kStop);
  EXPECT_TRUE(r.stopped);
  EXPECT_FALSE(r.collided);
  EXPECT_EQ(r.pose, env.pose());

  const render::Frame& f = env.Observe();
  const int n = env.world().config().image_size;
  EXPECT_EQ(f.width, n);
  EXPECT_EQ(f.height, n);
  EXPECT_EQ(f.rgb.size(), static_cast<size_t>(3 * n * n));
  EXPECT_EQ(f.depth.size(), static_cast<size_t>(n * n));
  EXPECT_EQ(f.semantic.size(), static_cast<size_t>(n * n));
  EXPECT_EQ(f.instance.size(), static_cast<size_t>(n * n));
  // The observation is the render of the world's camera at the pose.
  render::Frame direct;
  render::Render(env.world().scene(), env.world().CameraAt(env.pose()),
                 render::kAllOutputs, &direct);
  EXPECT_EQ(f.rgb, direct.rgb);
  EXPECT_EQ(f.depth, direct.depth);
  // The camera follows the agent config.
  const render::Camera cam = env.world().CameraAt(Pose{1, 2, 10});
  EXPECT_DOUBLE_EQ(cam.x, 1);
  EXPECT_DOUBLE_EQ(cam.z, 2);
  EXPECT_DOUBLE_EQ(cam.y, env.world().config().camera_height_m);
  EXPECT_NEAR(cam.yaw_rad, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(cam.fov_deg, env.world().config().fov_deg);
}

TEST(EnvTest, ObserveRendersOnlyTheSelectedOutputs) {
  Env env(TwoRoomsWorld(), render::kDepth);
  env.Reset(Pose{2, 1.5, 0});
  const render::Frame& f = env.Observe();
  EXPECT_TRUE(f.rgb.empty());
  EXPECT_FALSE(f.depth.empty());
  // Looking east through the door at the kitchen's east wall (x = 7.925).
  const size_t c = static_cast<size_t>(f.height / 2) * f.width + f.width / 2;
  EXPECT_NEAR(f.depth[c], 7.925 - 2, 0.01);
}

TEST(EnvTest, CollidedIsSetWhenWalkingIntoAWall) {
  Env env(TwoRoomsWorld());
  env.Reset(Pose{3.5, 0.5, 0});  // facing the shared wall beside the door
  const StepResult r = env.Step(sim::kForward);
  EXPECT_TRUE(r.collided);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.pose, (Pose{3.5, 0.5, 0}));
  EXPECT_EQ(env.pose(), r.pose);
  // Turning away and walking is free again.
  env.Step(sim::kTurnRight);
  for (int k = 0; k < 19; ++k) env.Step(sim::kTurnRight);  // heading 20: west
  const StepResult w = env.Step(sim::kForward);
  EXPECT_FALSE(w.collided);
  EXPECT_DOUBLE_EQ(w.pose.x, 3.0);
}

// Eight agents in a generated house, each with its own start and its own
// random action sequence: stepping them in an EnvBatch across threads gives
// the same poses and frames as stepping eight Envs one by one.
TEST(EnvTest, BatchMatchesSeparateEnvs) {
  auto world = std::make_shared<const HouseWorld>(sim::GenerateHouse(11),
                                                  sim::AgentConfig{});
  const sim::NavMap& nav = world->nav();
  constexpr int kEnvs = 8, kSteps = 25;
  // Starts: free cells spread over the house.
  std::vector<Pose> starts;
  Rng rng(12345);
  while (static_cast<int>(starts.size()) < kEnvs) {
    const int i = rng.UniformInt(0, nav.grid_nx() - 1);
    const int j = rng.UniformInt(0, nav.grid_nz() - 1);
    if (!nav.CellFree(i, j)) continue;
    double x, z;
    nav.CellCenter(i, j, &x, &z);
    starts.push_back(Pose{x, z, rng.UniformInt(0, 39)});
  }
  std::vector<std::vector<int>> actions(kSteps, std::vector<int>(kEnvs));
  for (auto& step : actions)
    for (int& a : step) {
      // Mostly forward, so that agents move and sometimes collide.
      const int r = rng.UniformInt(0, 9);
      a = r < 6 ? sim::kForward : r < 8 ? sim::kTurnLeft : sim::kTurnRight;
    }

  std::vector<Env> separate;
  std::vector<Env> for_batch;
  for (const Pose& p : starts) {
    separate.emplace_back(world);
    separate.back().Reset(p);
    for_batch.emplace_back(world);
    for_batch.back().Reset(p);
  }
  EnvBatch batch(std::move(for_batch), /*num_threads=*/4);
  ASSERT_EQ(batch.size(), kEnvs);
  int moved = 0, collided = 0;
  std::vector<StepResult> results;
  for (int s = 0; s < kSteps; ++s) {
    batch.Step(actions[s], &results);
    ASSERT_EQ(static_cast<int>(results.size()), kEnvs);
    for (int i = 0; i < kEnvs; ++i) {
      const Pose before = separate[i].pose();
      const StepResult expected = separate[i].Step(actions[s][i]);
      const render::Frame& frame = separate[i].Observe();
      EXPECT_EQ(results[i].pose, expected.pose) << "env " << i << " step " << s;
      EXPECT_EQ(results[i].collided, expected.collided) << i << " " << s;
      EXPECT_EQ(results[i].stopped, expected.stopped) << i << " " << s;
      EXPECT_EQ(batch.env(i).pose(), expected.pose);
      EXPECT_TRUE(batch.frame(i).rgb == frame.rgb)
          << "env " << i << " step " << s << ": RGB differs";
      EXPECT_TRUE(batch.frame(i).depth == frame.depth) << i << " " << s;
      EXPECT_TRUE(batch.frame(i).semantic == frame.semantic) << i << " " << s;
      moved += !(expected.pose.x == before.x && expected.pose.z == before.z);
      collided += expected.collided;
    }
  }
  EXPECT_GT(moved, 10);  // 32 of the 200 steps move an agent
  EXPECT_GT(collided, 0);
  // Different agents see different things.
  EXPECT_FALSE(batch.frame(0).rgb == batch.frame(1).rgb);
}

TEST(EnvTest, BatchStepChecksTheActionCount) {
  auto world = TwoRoomsWorld();
  std::vector<Env> envs;
  envs.emplace_back(world);
  envs.back().Reset(Pose{2, 1.5, 0});
  envs.emplace_back(world);
  envs.back().Reset(Pose{6, 1.5, 20});
  EnvBatch batch(std::move(envs), 2);
  std::vector<StepResult> results;
  EXPECT_THROW(batch.Step({sim::kForward}, &results), InternalError);
  batch.Step({sim::kForward, sim::kForward}, &results);
  EXPECT_DOUBLE_EQ(results[0].pose.x, 2.5);
  EXPECT_DOUBLE_EQ(results[1].pose.x, 5.5);
}

}  // namespace
}  // namespace nmc::env
