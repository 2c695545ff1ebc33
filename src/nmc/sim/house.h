// The house model: rooms on a floor plan, doors between them, and objects.
//
// World frame: metres; x east, z south, y up; the floor is y = 0. Rooms are
// axis-aligned cells of the floor plan that tile the house footprint; walls
// of thickness wall_thickness_m are centred on the cells' edges, so a room's
// free interior is its cell shrunk by half a wall on each side.
#ifndef NMC_SIM_HOUSE_H_
#define NMC_SIM_HOUSE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "nmc/sim/types.h"

namespace nmc::sim {

inline constexpr int kHouseFormatVersion = 1;
// What ValidateHouse accepts: at most this many rooms, coordinates within
// +-kMaxCoordinateM, a house at most kMaxHouseSideM on a side.
inline constexpr int kMaxRooms = 64;
inline constexpr double kMaxCoordinateM = 1000;
inline constexpr double kMaxHouseSideM = 100;

// An axis-aligned rectangle in the floor plane, x0 <= x1, z0 <= z1 (metres).
struct Rect {
  double x0 = 0, z0 = 0, x1 = 0, z1 = 0;
  double Width() const { return x1 - x0; }
  double Depth() const { return z1 - z0; }
  double Area() const { return Width() * Depth(); }
  double CenterX() const { return 0.5 * (x0 + x1); }
  double CenterZ() const { return 0.5 * (z0 + z1); }
  bool Contains(double x, double z) const {
    return x >= x0 && x <= x1 && z >= z0 && z <= z1;
  }
  // Returns this rectangle grown by m on every side (shrunk if m < 0).
  Rect Inflated(double m) const { return {x0 - m, z0 - m, x1 + m, z1 + m}; }
  bool Overlaps(const Rect& o) const {
    return x0 < o.x1 && o.x0 < x1 && z0 < o.z1 && o.z0 < z1;
  }
  // Distance from (x, z) to the rectangle (0 inside).
  double Distance(double x, double z) const;
};

struct Room {
  RoomType type = RoomType::kLivingRoom;
  Rect cell;  // the floor-plan cell; walls are centred on its edges
};

// A doorway: an opening in the wall shared by two rooms. The opening is the
// segment (x0, z0)-(x1, z1) on the wall's centre line; it is axis-aligned.
struct Door {
  int room_a = -1;
  int room_b = -1;
  double x0 = 0, z0 = 0, x1 = 0, z1 = 0;
  bool Vertical() const { return x0 == x1; }  // wall runs along z
  double Width() const { return Vertical() ? z1 - z0 : x1 - x0; }
  double CenterX() const { return 0.5 * (x0 + x1); }
  double CenterZ() const { return 0.5 * (z0 + z1); }
};

// An object instance. Its unit-frame shape (catalog.h) is scaled to
// (width_m, height_m, depth_m), turned by quarter_turns * 90 degrees about y
// and placed with the centre of its base at (x, base_y, z).
struct Object {
  int type = 0;          // object type id (catalog.h)
  int room = -1;         // index of the room that holds it
  double x = 0, z = 0;   // base centre (metres)
  double base_y = 0;     // height of its base above the floor (metres)
  int quarter_turns = 0; // 0..3; its front (+z in the unit frame) faces
                         // FrontDirection(quarter_turns)
  double width_m = 1, height_m = 1, depth_m = 1;
  int color = 0;         // colour index (types.h)
  int support = -1;      // index of the object it stands on, or -1

  // World-frame footprint (axis-aligned because turns are quarter turns).
  Rect Footprint() const;
  double TopY() const { return base_y + height_m; }
};

// Unit vector (dx, dz) that an object's front faces after `quarter_turns`.
void FrontDirection(int quarter_turns, double* dx, double* dz);
// Maps a unit-frame point (ux, uz) of an object to world (x, z).
void ObjectToWorld(const Object& o, double ux, double uz, double* x,
                   double* z);

struct House {
  std::string name;       // "house_00017"
  uint64_t seed = 0;      // generator seed (0 for hand-made houses)
  double wall_height_m = 2.7;
  double wall_thickness_m = 0.15;
  double door_height_m = 2.1;
  double railing_height_m = 1.0;  // wall height around outdoor rooms
  std::vector<Room> rooms;
  std::vector<Door> doors;
  std::vector<Object> objects;

  // Union of all room cells.
  Rect Bounds() const;
  // Index of the room whose cell contains (x, z), or -1. Points on a shared
  // edge go to the lower index.
  int RoomAt(double x, double z) const;
  // The free interior of room r (cell shrunk by half a wall).
  Rect Interior(int r) const;
  // Indices of the doors of room r.
  std::vector<int> DoorsOf(int r) const;
  // Height of the walls around room r (lower for outdoor rooms).
  double WallHeight(int r) const;
};

// Room adjacency through doors: neighbours[r] lists (room, door) pairs.
struct RoomGraph {
  struct Edge {
    int room;
    int door;
  };
  std::vector<std::vector<Edge>> neighbours;
  // True iff every room can be reached from room 0.
  bool Connected() const;
  // Fewest doors between rooms a and b, or -1 if unreachable.
  int Hops(int a, int b) const;
};
RoomGraph BuildRoomGraph(const House& house);

// Checks that `house` is consistent: rooms don't overlap, doors join two
// rooms whose cells share the door's segment, every room is reachable
// through doors, objects lie in their room, indices and enums are in range,
// sizes and coordinates are bounded (kMax* above). Throws InputError naming `source` and the
// offending field.
void ValidateHouse(const House& house, const std::string& source);

}  // namespace nmc::sim

#endif  // NMC_SIM_HOUSE_H_
