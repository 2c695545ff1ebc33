#include "nmc/env/env.h"

#include <cmath>

#include "nmc/core/check.h"
#include "nmc/sim/bounds.h"

namespace nmc::env {

HouseWorld::HouseWorld(sim::House house, const sim::AgentConfig& config)
    : house_(std::move(house)), config_(config) {
  nav_ = std::make_unique<sim::NavMap>(house_, config_);
  scene_ = std::make_unique<render::Scene>(house_);
}

render::Camera HouseWorld::CameraAt(const sim::Pose& pose) const {
  // Every rendered pose passes here, wherever it came from (an
  // environment, a trace, Python): Embree aborts on rays from non-finite
  // or enormous origins.
  sim::CheckPointInHouse(house_, pose.x, pose.z, "pose");
  if (pose.heading < 0 || pose.heading >= config_.num_headings)
    ThrowInputError("pose", "heading " + std::to_string(pose.heading),
                    "expected 0 to " + std::to_string(config_.num_headings - 1));
  render::Camera c;
  c.x = pose.x;
  c.z = pose.z;
  c.y = config_.camera_height_m;
  c.yaw_rad = 2 * M_PI * pose.heading / config_.num_headings;
  c.fov_deg = config_.fov_deg;
  c.width = c.height = config_.image_size;
  return c;
}

Env::Env(std::shared_ptr<const HouseWorld> world, int outputs)
    : world_(std::move(world)), outputs_(outputs) {
  NMC_CHECK(world_ != nullptr);
}

void Env::Reset(const sim::Pose& pose) {
  if (pose.heading < 0 || pose.heading >= world_->config().num_headings)
    ThrowInputError("reset pose", "heading",
                    "expected 0.." + std::to_string(world_->config().num_headings - 1));
  if (!world_->nav().IsFree(pose.x, pose.z))
    ThrowInputError("reset pose", "position",
                    "(" + std::to_string(pose.x) + ", " + std::to_string(pose.z) +
                        ") is inside a wall or an object, or outside the house");
  pose_ = pose;
}

StepResult Env::Step(int action) {
  const sim::StepOutcome o = world_->nav().Step(pose_, action);
  pose_ = o.pose;
  return {o.pose, o.collided, action == sim::kStop};
}

const render::Frame& Env::Observe() {
  render::Render(world_->scene(), world_->CameraAt(pose_), outputs_, &frame_);
  return frame_;
}

EnvBatch::EnvBatch(std::vector<Env> envs, int num_threads)
    : envs_(std::move(envs)), frames_(envs_.size(), nullptr), pool_(num_threads) {}

void EnvBatch::Step(const std::vector<int>& actions,
                    std::vector<StepResult>* results) {
  NMC_CHECK(actions.size() == envs_.size());
  results->resize(envs_.size());
  pool_.ParallelFor(size(), [&](int i, int) {
    (*results)[i] = envs_[i].Step(actions[i]);
    frames_[i] = &envs_[i].Observe();
  });
}

}  // namespace nmc::env
