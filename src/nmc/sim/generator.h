// Procedural house generator: deterministic from a seed.
#ifndef NMC_SIM_GENERATOR_H_
#define NMC_SIM_GENERATOR_H_

#include <cstdint>

#include "nmc/core/json_util.h"
#include "nmc/core/settings.h"
#include "nmc/sim/house.h"

namespace nmc::sim {

struct GeneratorConfig {
  int min_rooms = 6;               // rooms per house, drawn uniformly
  int max_rooms = 12;              //   from [min_rooms, max_rooms] (<= 15)
  double area_scale = 1.6;         // multiplies every room's drawn area
  double max_aspect = 2.6;         // longest/shortest side of a room
  double max_house_aspect = 3.5;   // footprint aspect drawn from [1, this]
  double min_side_m = 2.2;         // shortest side of any room cell
  double door_width_m = 1.0;       // opening width (centre line)
  double extra_door_prob = 0.2;    // chance of each loop-closing door
  double object_density = 1.0;     // multiplies every room prior
  double wall_height_m = 2.7;
  double wall_thickness_m = 0.15;
  double clearance_m = 0.15;       // body radius + margin used while placing
  double approach_m = 0.8;         // a free spot this close to each object
  int max_layout_attempts = 3000;  // floor plans tried before giving up
                                   //   (then a room fewer)
};

const FieldTable<GeneratorConfig>& GeneratorConfigFields();
GeneratorConfig GeneratorConfigFromJson(const JsonReader& r);
Json GeneratorConfigToJson(const GeneratorConfig& c);

// Generates a house: 6 to 12 rooms (by config) of the 12 types with
// sensible sizes and adjacencies, doors so that every room is reachable,
// objects placed by room priors with colours. The same seed and config
// always give the same house. Throws InternalError if no valid plan is found
// within max_layout_attempts (never seen with the default config).
House GenerateHouse(uint64_t seed, const GeneratorConfig& config = {});

}  // namespace nmc::sim

#endif  // NMC_SIM_GENERATOR_H_
