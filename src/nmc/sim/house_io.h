// The versioned JSON house format.
//
//   {"format": "nmc-house", "version": 1, "name": ..., "seed": ...,
//    "wall_height_m": ..., "wall_thickness_m": ..., "door_height_m": ...,
//    "railing_height_m": ...,
//    "rooms":   [{"type": "kitchen", "cell": [x0, z0, x1, z1]}, ...],
//    "doors":   [{"rooms": [a, b], "segment": [x0, z0, x1, z1]}, ...],
//    "objects": [{"type": "sofa", "room": 2, "position": [x, base_y, z],
//                 "quarter_turns": 1, "size": [w, h, d], "color": "red",
//                 "support": -1}, ...]}
#ifndef NMC_SIM_HOUSE_IO_H_
#define NMC_SIM_HOUSE_IO_H_

#include <string>

#include "nmc/core/json_util.h"
#include "nmc/sim/house.h"

namespace nmc::sim {

Json HouseToJson(const House& house);
// Parses and validates (ValidateHouse); throws InputError naming the source
// and the field on any problem.
House HouseFromJson(const Json& j, const std::string& source);
// Writes the house to `path` atomically.
void SaveHouse(const std::string& path, const House& house);
// Reads, parses and validates the house file at `path`.
House LoadHouse(const std::string& path);

}  // namespace nmc::sim

#endif  // NMC_SIM_HOUSE_IO_H_
