// Wall geometry derived from a house's floor plan, shared by collision
// (nav.h) and rendering.
#ifndef NMC_SIM_WALLS_H_
#define NMC_SIM_WALLS_H_

#include <vector>

#include "nmc/sim/house.h"

namespace nmc::sim {

// An axis-aligned wall box: footprint in the floor plane and a vertical
// extent [y0, y1] (metres). room_neg / room_pos are the rooms on the two
// sides of the wall line (-x/-z side and +x/+z side), -1 for outside; they
// decide what colour each face shows.
struct WallBox {
  Rect footprint;
  double y0 = 0, y1 = 0;
  bool vertical = false;  // the wall line runs along z (constant x)
  int room_neg = -1;
  int room_pos = -1;
};

// Builds the walls of `house`: every cell edge that separates two different
// rooms or a room from the outside, with gaps at doorways and a lintel above
// each doorway. Walls are as tall as the taller of their two sides (outdoor
// rooms have railings).
std::vector<WallBox> BuildWalls(const House& house);

}  // namespace nmc::sim

#endif  // NMC_SIM_WALLS_H_
