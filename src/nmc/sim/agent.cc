#include "nmc/sim/agent.h"

#include <cmath>

#include "nmc/core/check.h"

namespace nmc::sim {

const char* ActionName(int action) {
  static const char* const kNames[kNumActions] = {"forward", "turn_left",
                                                  "turn_right", "stop"};
  NMC_CHECK(action >= 0 && action < kNumActions);
  return kNames[action];
}

const FieldTable<AgentConfig>& AgentConfigFields() {
  using C = AgentConfig;
  static const FieldTable<C> t =
      FieldTable<C>("AgentConfig", "agent setting")
          .Real("step_m", &C::step_m, Range::OpenClosed(0, 2), "forward move length, m")
          .Int("num_headings", &C::num_headings, 4, 360, "headings are multiples of 360/this")
          .Real("radius_m", &C::radius_m, Range::Open(0, 1), "body radius for collisions, m")
          .Int("collision_samples", &C::collision_samples, 1, 100,
               "points checked along a forward move")
          .Real("body_min_y_m", &C::body_min_y_m, Range::Any(),
                "objects entirely below this height don't block, m")
          .Real("body_max_y_m", &C::body_max_y_m, Range::Any(),
                "objects entirely above this height don't block, m")
          .Real("camera_height_m", &C::camera_height_m, Range::Open(0, 3), "camera height, m")
          .Real("fov_deg", &C::fov_deg, Range::Open(1, 170),
                "vertical field of view (= horizontal: frames are square), degrees")
          .Int("image_size", &C::image_size, 8, 1024, "frame side, pixels")
          .Real("grid_cell_m", &C::grid_cell_m, Range::Closed(0.01, 0.5),
                "occupancy-grid resolution, m");
  return t;
}

AgentConfig AgentConfigFromJson(const JsonReader& r) { return AgentConfigFields().FromJson(r); }
Json AgentConfigToJson(const AgentConfig& c) { return AgentConfigFields().ToJson(c); }

void HeadingDirection(int h, int num_headings, double* dx, double* dz) {
  const double yaw = 2 * M_PI * h / num_headings;
  *dx = std::cos(yaw);
  *dz = std::sin(yaw);
  // Snap tiny values so that axis headings move exactly along an axis.
  if (std::abs(*dx) < 1e-12) *dx = 0;
  if (std::abs(*dz) < 1e-12) *dz = 0;
}

int NearestHeading(double dx, double dz, int num_headings) {
  double yaw = std::atan2(dz, dx);
  if (yaw < 0) yaw += 2 * M_PI;
  const int h = static_cast<int>(std::lround(yaw / (2 * M_PI) * num_headings));
  return h % num_headings;
}

}  // namespace nmc::sim
