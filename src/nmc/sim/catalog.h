// The 50 object types: names, realistic sizes, 3D shapes built from
// primitives, where they go (room priors and placement) and which colours
// they come in.
//
// Shapes are given in a unit object frame: x and z in [-0.5, 0.5], y in
// [0, 1], the object's front facing +z (a sofa's seat, a fridge's door, a
// picture's face). An instance scales the unit frame to its size
// (width_m along x, height_m along y, depth_m along z) and turns it by a
// multiple of 90 degrees about y.
#ifndef NMC_SIM_CATALOG_H_
#define NMC_SIM_CATALOG_H_

#include <string>
#include <vector>

#include "nmc/core/image.h"
#include "nmc/sim/types.h"

namespace nmc::sim {

inline constexpr int kNumObjectTypes = 50;

enum class PrimitiveKind : int {
  kBox = 0,       // axis-aligned box
  kCylinder = 1,  // vertical (y-axis) cylinder with an elliptic section
  kSphere = 2,    // ellipsoid
};

// A part takes the instance's colour (kMain) or a fixed neutral material.
// The kMain parts must make up most of what the camera sees of the object,
// so that the instance colour is its dominant rendered colour.
enum class PartMaterial : int {
  kMain = 0,   // the instance's colour
  kDark,       // near-black: screens, tyres, handles
  kMetal,      // light grey: steel, chrome
  kWood,       // mid brown wood
  kGlass,      // pale blue-grey
  kLight,      // warm white: lamp bulbs and shades
  kSoil,       // dark earth (plant pots)
  kLeaf,       // green foliage
};
// The fixed colour of a non-main material.
Rgb MaterialRgb(PartMaterial m);

// One primitive in the unit object frame.
struct ShapePart {
  PrimitiveKind kind = PrimitiveKind::kBox;
  float cx = 0, cy = 0.5f, cz = 0;  // centre (unit frame)
  float sx = 1, sy = 1, sz = 1;     // full extents (unit frame)
  PartMaterial material = PartMaterial::kMain;
};

// How the generator places an object type.
enum class Placement : int {
  kAgainstWall = 0,  // on the floor, back against a wall, facing the room
  kFreeStanding,     // on the floor, away from the walls (tables, rugs)
  kWallMounted,      // hung on a wall at mount_height_m (frames, clocks)
  kOnSupport,        // on top of a support object (vase on a table)
  kCorner,           // on the floor in a room corner (plants, lamps, fans)
};

// Where an object type occurs: in rooms of `room`, with probability
// `probability` that a room of that type has at least one, and at most
// `max_count` of them.
struct RoomPrior {
  RoomType room;
  float probability;
  int max_count;
};

struct ObjectTypeInfo {
  std::string name;        // single token with underscores: "coffee_machine"
  float width_m = 1;       // nominal size along the unit frame's x
  float height_m = 1;      // along y
  float depth_m = 1;       // along z (front to back)
  float size_jitter = 0.1f;  // instances scale each axis by 1 +- this
  Placement placement = Placement::kAgainstWall;
  float mount_height_m = 0;  // bottom edge above the floor (kWallMounted)
  bool is_support = false;   // kOnSupport objects may stand on its top
  bool tiny = false;         // too small to ask questions about (EQA drops)
  std::vector<ShapePart> parts;
  std::vector<RoomPrior> rooms;  // for kOnSupport: the rooms of its support
  std::vector<int> colors;       // colour indices an instance may take
};

// The catalogue, indexed by object type id (0 .. kNumObjectTypes - 1).
const std::vector<ObjectTypeInfo>& ObjectCatalog();

// Returns the type id of `name`, or -1.
int ObjectTypeId(const std::string& name);

}  // namespace nmc::sim

#endif  // NMC_SIM_CATALOG_H_
