// Range checks for points that come from outside (a trace, Python, a flag)
// before they reach geometry: ray casting, pixel coordinates, grid cells.
#ifndef NMC_SIM_BOUNDS_H_
#define NMC_SIM_BOUNDS_H_

#include <string>

#include "nmc/sim/house.h"

namespace nmc::sim {

// How far outside the union of room cells a checked point may lie (metres):
// room for a camera on a wall or an outdoor railing, not more.
constexpr double kPointMarginM = 1.0;

// Throws InputError naming `what` and the point unless (x, z) is finite and
// within house.Bounds() widened by kPointMarginM.
void CheckPointInHouse(const House& house, double x, double z, const std::string& what);

}  // namespace nmc::sim

#endif  // NMC_SIM_BOUNDS_H_
