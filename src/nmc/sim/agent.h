// House3D's agent: a pose on the floor plane with a quantised heading, four
// discrete actions, and the settings that define them.
#ifndef NMC_SIM_AGENT_H_
#define NMC_SIM_AGENT_H_

#include <string>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"

namespace nmc::sim {

// EQA's action ids.
enum Action : int {
  kForward = 0,
  kTurnLeft = 1,
  kTurnRight = 2,
  kStop = 3,
};
inline constexpr int kNumActions = 4;
const char* ActionName(int action);

// Agent and camera settings (defaults: House3D as used by EQA).
struct AgentConfig {
  double step_m = 0.5;         // forward move length
  int num_headings = 40;       // headings are multiples of 360/num_headings
  double radius_m = 0.1;       // body radius for collisions
  int collision_samples = 10;  // points checked along a forward move
  double body_min_y_m = 0.1;   // objects entirely below this don't block
  double body_max_y_m = 1.5;   // objects entirely above this don't block
  double camera_height_m = 1.0;
  double fov_deg = 60;         // vertical (= horizontal: frames are square)
  int image_size = 64;         // frame side in pixels
  double grid_cell_m = 0.05;   // occupancy-grid resolution

  double turn_deg() const { return 360.0 / num_headings; }
};

// Reads fields present in `r` over the defaults (unknown fields are errors)
// and validates ranges; throws InputError naming the field.
const FieldTable<AgentConfig>& AgentConfigFields();
AgentConfig AgentConfigFromJson(const JsonReader& r);
Json AgentConfigToJson(const AgentConfig& c);

// Position (metres) and heading index in [0, num_headings). Heading h looks
// along (cos yaw, sin yaw) in (x, z) with yaw = h * 360 / num_headings
// degrees. Seen from above with x east and z south, increasing h turns
// clockwise, so kTurnRight increments h and kTurnLeft decrements it.
struct Pose {
  double x = 0, z = 0;
  int heading = 0;
  bool operator==(const Pose& o) const {
    return x == o.x && z == o.z && heading == o.heading;
  }
};

// Unit view direction of heading `h`.
void HeadingDirection(int h, int num_headings, double* dx, double* dz);
// The heading index nearest to the direction (dx, dz).
int NearestHeading(double dx, double dz, int num_headings);

}  // namespace nmc::sim

#endif  // NMC_SIM_AGENT_H_
