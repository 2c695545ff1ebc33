// Hand-made tiny houses for tests. Header-only; every house is built with
// the House defaults for wall, door and railing heights and wall thickness
// (2.7 m, 0.15 m, 2.1 m, 1.0 m) and has no objects unless a test adds some.
#ifndef NMC_SIM_TEST_HOUSES_H_
#define NMC_SIM_TEST_HOUSES_H_

#include <algorithm>
#include <cmath>
#include <string>

#include "nmc/sim/catalog.h"
#include "nmc/sim/house.h"

namespace nmc::sim::testing {

// A house with the default heights and no rooms yet.
inline House EmptyHouse(const std::string& name) {
  House h;
  h.name = name;
  h.seed = 0;
  h.wall_height_m = 2.7;
  h.wall_thickness_m = 0.15;
  h.door_height_m = 2.1;
  h.railing_height_m = 1.0;
  return h;
}

inline Door MakeDoor(int a, int b, double x0, double z0, double x1,
                     double z1) {
  Door d;
  d.room_a = a;
  d.room_b = b;
  d.x0 = x0;
  d.z0 = z0;
  d.x1 = x1;
  d.z1 = z1;
  return d;
}

// (a) One 4 x 3 m living room, cell {0, 0, 4, 3}. Its free interior is
// {0.075, 0.075, 3.925, 2.925}.
inline House OneRoom() {
  House h = EmptyHouse("one_room");
  h.rooms.push_back({RoomType::kLivingRoom, {0, 0, 4, 3}});
  return h;
}

// (b) A living room {0, 0, 4, 3} (room 0) and a kitchen {4, 0, 8, 3}
// (room 1) joined by a 1 m door on x = 4 from z = 1 to z = 2.
inline House TwoRooms() {
  House h = EmptyHouse("two_rooms");
  h.rooms.push_back({RoomType::kLivingRoom, {0, 0, 4, 3}});
  h.rooms.push_back({RoomType::kKitchen, {4, 0, 8, 3}});
  h.doors.push_back(MakeDoor(0, 1, 4, 1, 4, 2));
  return h;
}

// Three 4 x 3 m rooms in a row, {0,0,4,3} (room 0), {4,0,8,3} (room 1) and
// {8,0,12,3} (room 2), of types a, b, c: door 0 on x = 4 and door 1 on
// x = 8, both 1 m wide from z = 1 to z = 2.
inline House ThreeRoomRow(const std::string& name, RoomType a, RoomType b, RoomType c) {
  House h = EmptyHouse(name);
  h.rooms.push_back({a, {0, 0, 4, 3}});
  h.rooms.push_back({b, {4, 0, 8, 3}});
  h.rooms.push_back({c, {8, 0, 12, 3}});
  h.doors.push_back(MakeDoor(0, 1, 4, 1, 4, 2));
  h.doors.push_back(MakeDoor(1, 2, 8, 1, 8, 2));
  return h;
}

// TwoRooms without its door: the kitchen cannot be reached.
inline House TwoRoomsNoDoor() {
  House h = TwoRooms();
  h.name = "two_rooms_no_door";
  h.doors.clear();
  return h;
}

// (c) A 1.2 m wide, 8 m long hallway {0, 0, 8, 1.2}.
inline House Corridor() {
  House h = EmptyHouse("corridor");
  h.rooms.push_back({RoomType::kHallway, {0, 0, 8, 1.2}});
  return h;
}

// (d) An L: a hallway A {0, 0, 1.5, 5} (room 0) running south-north and a
// hallway B {1.5, 3.5, 6, 5} (room 1) running east from A's north end, open
// to A over their whole shared edge (a door on x = 1.5 from z = 3.5 to
// z = 5). Outside the L, south-east of (1.5, 3.5), there is no house.
//
// The walls around the inside corner: on x = 1.5 a wall {1.425, -0.075,
// 1.575, 3.5} (it stops at the door) and on z = 3.5 a wall {1.425, 3.425,
// 6.075, 3.575}. The free space (walls inflated by the body radius) has its
// one reflex corner round the obstacle corner LShapeCorner() = (1.425,
// 3.575): a shortest path from A's south part into B bends there.
inline House LShape() {
  House h = EmptyHouse("l_shape");
  h.rooms.push_back({RoomType::kHallway, {0, 0, 1.5, 5}});
  h.rooms.push_back({RoomType::kHallway, {1.5, 3.5, 6, 5}});
  h.doors.push_back(MakeDoor(0, 1, 1.5, 3.5, 1.5, 5));
  return h;
}
inline void LShapeCorner(double* x, double* z) {
  *x = 1.5 - 0.075;
  *z = 3.5 + 0.075;
}

// An outdoor room: a 4 x 3 m balcony {0, 0, 4, 3} (railings, no ceiling).
inline House OneBalcony() {
  House h = EmptyHouse("one_balcony");
  h.rooms.push_back({RoomType::kBalcony, {0, 0, 4, 3}});
  return h;
}

// Length of the shortest path from (sx, sz) to (tx, tz) for a disc of radius
// r that must keep its centre at least r from the point (cx, cz), when the
// straight segment is blocked by the obstacle whose convex corner that point
// is, so the path wraps round it on the free (reflex) side: two tangents and
// the arc between them. The arc's angle is the reflex angle at the corner
// between the two ends (2 pi - the short angle) less the two tangent angles
// acos(r / d). Both ends must be further than r from the corner.
inline double PathAroundPoint(double sx, double sz, double cx, double cz,
                              double tx, double tz, double r) {
  const double d1 = std::hypot(sx - cx, sz - cz);
  const double d2 = std::hypot(tx - cx, tz - cz);
  const double t1 = std::sqrt(d1 * d1 - r * r);
  const double t2 = std::sqrt(d2 * d2 - r * r);
  const double a1 = std::atan2(sz - cz, sx - cx);
  const double a2 = std::atan2(tz - cz, tx - cx);
  double short_angle = std::abs(a1 - a2);
  if (short_angle > M_PI) short_angle = 2 * M_PI - short_angle;
  const double arc =
      2 * M_PI - short_angle - std::acos(r / d1) - std::acos(r / d2);
  return t1 + t2 + r * std::max(0.0, arc);
}

// An object of type `type_name` (catalog.h) in room `room` with its base
// centre at (x, z) on the floor, its front facing FrontDirection(turns), of
// the given size and colour.
inline Object MakeObject(const std::string& type_name, int room, double x,
                         double z, int quarter_turns, double width_m,
                         double height_m, double depth_m, int color) {
  Object o;
  o.type = ObjectTypeId(type_name);
  o.room = room;
  o.x = x;
  o.z = z;
  o.base_y = 0;
  o.quarter_turns = quarter_turns;
  o.width_m = width_m;
  o.height_m = height_m;
  o.depth_m = depth_m;
  o.color = color;
  o.support = -1;
  return o;
}

}  // namespace nmc::sim::testing

#endif  // NMC_SIM_TEST_HOUSES_H_
