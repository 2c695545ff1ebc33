// A house as a triangle scene for Embree, with per-triangle material,
// semantic class and instance id.
#ifndef NMC_RENDER_SCENE_H_
#define NMC_RENDER_SCENE_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "nmc/core/image.h"
#include "nmc/sim/house.h"

namespace nmc::render {

// Surface pattern evaluated per pixel from the hit point (floors only).
enum class Pattern : uint8_t {
  kPlain = 0,
  kTiles,       // checkerboard of square tiles
  kSmallTiles,  // bathroom-size tiles
  kPlanks,      // wood planks along x
  kStone,       // large uneven slabs
};

// What the renderer needs to know about one triangle.
struct TriangleInfo {
  float r, g, b;        // shaded colour (albedo x fixed directional light)
  uint8_t semantic;     // class (sim/types.h)
  uint8_t pattern;      // Pattern
  uint16_t instance;    // object index + 1, 0 for walls, floors, ceilings
};

// Triangle soup of a house: walls, floors, ceilings (indoor rooms) and every
// object's primitives. Built once per house; immutable and thread-safe to
// trace afterwards.
class Scene {
 public:
  explicit Scene(const sim::House& house);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  int num_triangles() const { return static_cast<int>(info_.size()); }
  const std::vector<TriangleInfo>& triangle_info() const { return info_; }
  // The committed Embree scene (an RTCScene; void* keeps Embree's header
  // out of this one).
  void* rtc_scene() const { return scene_; }
  double ceiling_height_m() const { return ceiling_m_; }

 private:
  void* scene_ = nullptr;
  std::vector<TriangleInfo> info_;
  double ceiling_m_ = 2.7;
};

// Wall, floor and ceiling colours of each room type (also used by maps).
Rgb WallColor(sim::RoomType t);
Rgb FloorColor(sim::RoomType t);
Rgb CeilingColor(sim::RoomType t);
Pattern FloorPattern(sim::RoomType t);
// Colour of the house's outside walls and of the sky.
Rgb ExteriorWallColor();
Rgb SkyColor();

}  // namespace nmc::render

#endif  // NMC_RENDER_SCENE_H_
