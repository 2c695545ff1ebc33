// The environment API: an agent in a house that steps actions and returns
// first-person observations. Lives in its own folder because it joins the
// simulator (sim/) and the renderer (render/, which itself reads sim/).
#ifndef NMC_ENV_ENV_H_
#define NMC_ENV_ENV_H_

#include <memory>
#include <vector>

#include "nmc/core/thread_pool.h"
#include "nmc/render/renderer.h"
#include "nmc/render/scene.h"
#include "nmc/sim/agent.h"
#include "nmc/sim/house.h"
#include "nmc/sim/nav.h"

namespace nmc::env {

// Everything about one house that environments share read-only: the house,
// its collision/navigation map and its render scene. Thread-safe to use
// from any number of environments at once.
class HouseWorld {
 public:
  HouseWorld(sim::House house, const sim::AgentConfig& config);
  const sim::House& house() const { return house_; }
  const sim::NavMap& nav() const { return *nav_; }
  const render::Scene& scene() const { return *scene_; }
  const sim::AgentConfig& config() const { return config_; }
  // The camera for `pose` under this world's agent config.
  render::Camera CameraAt(const sim::Pose& pose) const;

 private:
  sim::House house_;
  sim::AgentConfig config_;
  std::unique_ptr<sim::NavMap> nav_;
  std::unique_ptr<render::Scene> scene_;
};

struct StepResult {
  sim::Pose pose;
  bool collided = false;
  bool stopped = false;  // the action was stop
};

// One agent in a HouseWorld.
class Env {
 public:
  // `world` must outlive the Env. `outputs` selects what Observe renders.
  explicit Env(std::shared_ptr<const HouseWorld> world,
               int outputs = render::kAllOutputs);

  // Puts the agent at `pose`. Throws InputError if the pose is not free.
  void Reset(const sim::Pose& pose);
  // Applies one action (sim::Action) with the simulator's dynamics.
  StepResult Step(int action);
  // Renders the current view into the env's frame and returns it.
  const render::Frame& Observe();
  const sim::Pose& pose() const { return pose_; }
  const HouseWorld& world() const { return *world_; }

 private:
  std::shared_ptr<const HouseWorld> world_;
  int outputs_;
  sim::Pose pose_;
  render::Frame frame_;
};

// A batch of environments stepped and rendered across a thread pool.
class EnvBatch {
 public:
  // `num_threads` <= 0: one per core.
  explicit EnvBatch(std::vector<Env> envs, int num_threads = 0);
  int size() const { return static_cast<int>(envs_.size()); }
  Env& env(int i) { return envs_[i]; }
  // Steps env i with actions[i] and renders its new view, in parallel;
  // results[i] and frame(i) hold the outcome.
  void Step(const std::vector<int>& actions, std::vector<StepResult>* results);
  const render::Frame& frame(int i) const { return *frames_[i]; }

 private:
  std::vector<Env> envs_;
  std::vector<const render::Frame*> frames_;
  ThreadPool pool_;
};

}  // namespace nmc::env

#endif  // NMC_ENV_ENV_H_
