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

AgentConfig AgentConfigFromJson(const JsonReader& r) {
  AgentConfig c;
  if (!r.json().is_object()) r.Fail("expected an object of agent settings");
  for (auto it = r.json().begin(); it != r.json().end(); ++it) {
    const std::string& k = it.key();
    const JsonReader f = r.Field(k);
    if (k == "step_m") c.step_m = f.GetDouble();
    else if (k == "num_headings") c.num_headings = f.GetInt32();
    else if (k == "radius_m") c.radius_m = f.GetDouble();
    else if (k == "collision_samples") c.collision_samples = f.GetInt32();
    else if (k == "body_min_y_m") c.body_min_y_m = f.GetDouble();
    else if (k == "body_max_y_m") c.body_max_y_m = f.GetDouble();
    else if (k == "camera_height_m") c.camera_height_m = f.GetDouble();
    else if (k == "fov_deg") c.fov_deg = f.GetDouble();
    else if (k == "image_size") c.image_size = f.GetInt32();
    else if (k == "grid_cell_m") c.grid_cell_m = f.GetDouble();
    else f.Fail("unknown agent setting");
  }
  auto check = [&](bool ok, const char* field, const char* what) {
    if (!ok) r.Field(field).Fail(what);
  };
  if (r.Has("step_m")) check(c.step_m > 0 && c.step_m <= 2, "step_m", "expected (0, 2] m");
  if (r.Has("num_headings")) check(c.num_headings >= 4 && c.num_headings <= 360, "num_headings", "expected 4..360");
  if (r.Has("radius_m")) check(c.radius_m > 0 && c.radius_m < 1, "radius_m", "expected (0, 1) m");
  if (r.Has("collision_samples")) check(c.collision_samples >= 1 && c.collision_samples <= 100, "collision_samples", "expected 1..100");
  if (r.Has("fov_deg")) check(c.fov_deg > 1 && c.fov_deg < 170, "fov_deg", "expected (1, 170) degrees");
  if (r.Has("image_size")) check(c.image_size >= 8 && c.image_size <= 1024, "image_size", "expected 8..1024 pixels");
  if (r.Has("grid_cell_m")) check(c.grid_cell_m >= 0.01 && c.grid_cell_m <= 0.5, "grid_cell_m", "expected [0.01, 0.5] m");
  if (r.Has("camera_height_m")) check(c.camera_height_m > 0 && c.camera_height_m < 3, "camera_height_m", "expected (0, 3) m");
  return c;
}

Json AgentConfigToJson(const AgentConfig& c) {
  return Json{{"step_m", c.step_m},
              {"num_headings", c.num_headings},
              {"radius_m", c.radius_m},
              {"collision_samples", c.collision_samples},
              {"body_min_y_m", c.body_min_y_m},
              {"body_max_y_m", c.body_max_y_m},
              {"camera_height_m", c.camera_height_m},
              {"fov_deg", c.fov_deg},
              {"image_size", c.image_size},
              {"grid_cell_m", c.grid_cell_m}};
}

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
