#include "nmc/sim/house.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include "nmc/core/check.h"
#include "nmc/sim/catalog.h"

namespace nmc::sim {

double Rect::Distance(double x, double z) const {
  const double dx = std::max({x0 - x, 0.0, x - x1});
  const double dz = std::max({z0 - z, 0.0, z - z1});
  return std::sqrt(dx * dx + dz * dz);
}

void FrontDirection(int quarter_turns, double* dx, double* dz) {
  // Quarter turn 0 faces +z (south); each turn rotates the front by 90
  // degrees clockwise seen from above (south -> west -> north -> east).
  static const double kDx[4] = {0, -1, 0, 1};
  static const double kDz[4] = {1, 0, -1, 0};
  const int q = ((quarter_turns % 4) + 4) % 4;
  *dx = kDx[q];
  *dz = kDz[q];
}

void ObjectToWorld(const Object& o, double ux, double uz, double* x,
                   double* z) {
  // Scale to metres, then rotate so that local +z maps to FrontDirection.
  const double lx = ux * o.width_m, lz = uz * o.depth_m;
  double fx, fz;
  FrontDirection(o.quarter_turns, &fx, &fz);
  // Local +x is the front turned 90 degrees counter-clockwise seen from
  // above: (fz, -fx) maps +z=(0,1) front to +x=(1,0) for quarter turn 0.
  *x = o.x + lx * fz + lz * fx;
  *z = o.z - lx * fx + lz * fz;
}

Rect Object::Footprint() const {
  const bool swap = (quarter_turns % 2) != 0;
  const double hw = 0.5 * (swap ? depth_m : width_m);
  const double hd = 0.5 * (swap ? width_m : depth_m);
  return {x - hw, z - hd, x + hw, z + hd};
}

Rect House::Bounds() const {
  if (rooms.empty()) return {};
  Rect b = rooms[0].cell;
  for (const Room& r : rooms) {
    b.x0 = std::min(b.x0, r.cell.x0);
    b.z0 = std::min(b.z0, r.cell.z0);
    b.x1 = std::max(b.x1, r.cell.x1);
    b.z1 = std::max(b.z1, r.cell.z1);
  }
  return b;
}

int House::RoomAt(double x, double z) const {
  for (size_t i = 0; i < rooms.size(); ++i)
    if (rooms[i].cell.Contains(x, z)) return static_cast<int>(i);
  return -1;
}

Rect House::Interior(int r) const {
  NMC_CHECK(r >= 0 && r < static_cast<int>(rooms.size()));
  return rooms[r].cell.Inflated(-0.5 * wall_thickness_m);
}

std::vector<int> House::DoorsOf(int r) const {
  std::vector<int> out;
  for (size_t i = 0; i < doors.size(); ++i)
    if (doors[i].room_a == r || doors[i].room_b == r)
      out.push_back(static_cast<int>(i));
  return out;
}

double House::WallHeight(int r) const {
  return IsOutdoor(rooms[r].type) ? railing_height_m : wall_height_m;
}

RoomGraph BuildRoomGraph(const House& house) {
  RoomGraph g;
  g.neighbours.resize(house.rooms.size());
  for (size_t d = 0; d < house.doors.size(); ++d) {
    const Door& door = house.doors[d];
    g.neighbours[door.room_a].push_back({door.room_b, static_cast<int>(d)});
    g.neighbours[door.room_b].push_back({door.room_a, static_cast<int>(d)});
  }
  return g;
}

int RoomGraph::Hops(int a, int b) const {
  const int n = static_cast<int>(neighbours.size());
  NMC_CHECK(a >= 0 && a < n && b >= 0 && b < n);
  std::vector<int> dist(n, -1);
  std::deque<int> q{a};
  dist[a] = 0;
  while (!q.empty()) {
    const int r = q.front();
    q.pop_front();
    if (r == b) return dist[r];
    for (const Edge& e : neighbours[r])
      if (dist[e.room] < 0) {
        dist[e.room] = dist[r] + 1;
        q.push_back(e.room);
      }
  }
  return -1;
}

bool RoomGraph::Connected() const {
  for (size_t r = 1; r < neighbours.size(); ++r)
    if (Hops(0, static_cast<int>(r)) < 0) return false;
  return true;
}

namespace {

constexpr double kEps = 1e-6;

// True iff the segment [a0, a1] on the line `at` lies on an edge of `cell`
// perpendicular to that axis.
bool SegmentOnCellEdge(const Rect& cell, const Door& d) {
  if (d.Vertical()) {
    const bool on_line = std::abs(cell.x0 - d.x0) < kEps ||
                         std::abs(cell.x1 - d.x0) < kEps;
    return on_line && d.z0 >= cell.z0 - kEps && d.z1 <= cell.z1 + kEps;
  }
  const bool on_line =
      std::abs(cell.z0 - d.z0) < kEps || std::abs(cell.z1 - d.z0) < kEps;
  return on_line && d.x0 >= cell.x0 - kEps && d.x1 <= cell.x1 + kEps;
}

}  // namespace

void ValidateHouse(const House& h, const std::string& source) {
  auto fail = [&](const std::string& field, const std::string& what) {
    ThrowInputError(source, field, what);
  };
  if (!(h.wall_height_m > 0.5 && h.wall_height_m < 10))
    fail("wall_height_m", "expected a height between 0.5 and 10 m");
  if (!(h.wall_thickness_m > 0 && h.wall_thickness_m < 1))
    fail("wall_thickness_m", "expected a thickness between 0 and 1 m");
  if (!(h.door_height_m > 0 && h.door_height_m <= h.wall_height_m))
    fail("door_height_m", "expected a height in (0, wall_height_m]");
  if (!(h.railing_height_m > 0 && h.railing_height_m <= h.wall_height_m))
    fail("railing_height_m", "expected a height in (0, wall_height_m]");
  if (h.rooms.empty()) fail("rooms", "a house needs at least one room");
  const int nr = static_cast<int>(h.rooms.size());
  if (nr > kMaxRooms) fail("rooms", "more than " + std::to_string(kMaxRooms) + " rooms");
  for (int i = 0; i < nr; ++i) {
    const Rect& c = h.rooms[i].cell;
    const std::string f = "rooms[" + std::to_string(i) + "]";
    const int t = static_cast<int>(h.rooms[i].type);
    if (t < 0 || t >= kNumRoomTypes) fail(f + ".type", "unknown room type");
    if (!(c.Width() > 2 * h.wall_thickness_m &&
          c.Depth() > 2 * h.wall_thickness_m))
      fail(f + ".cell", "a room must be wider and deeper than two walls");
    // Grids and maps are sized by the house (a 0.05 m navigation grid):
    // bounded coordinates keep them to a few million cells.
    if (!(std::fabs(c.x0) <= kMaxCoordinateM && std::fabs(c.x1) <= kMaxCoordinateM &&
          std::fabs(c.z0) <= kMaxCoordinateM && std::fabs(c.z1) <= kMaxCoordinateM))
      fail(f + ".cell", "coordinates beyond +-" + std::to_string(int(kMaxCoordinateM)) + " m");
    for (int j = 0; j < i; ++j)
      if (c.Inflated(-kEps).Overlaps(h.rooms[j].cell))
        fail(f + ".cell", "overlaps rooms[" + std::to_string(j) + "]");
  }
  const Rect bounds = h.Bounds();
  if (bounds.Width() > kMaxHouseSideM || bounds.Depth() > kMaxHouseSideM)
    fail("rooms", "the house spans more than " + std::to_string(int(kMaxHouseSideM)) +
                      " m on a side");
  for (size_t i = 0; i < h.doors.size(); ++i) {
    const Door& d = h.doors[i];
    const std::string f = "doors[" + std::to_string(i) + "]";
    if (d.room_a < 0 || d.room_a >= nr || d.room_b < 0 || d.room_b >= nr ||
        d.room_a == d.room_b)
      fail(f, "room_a and room_b must be two different room indices");
    if (!(d.x0 == d.x1 || d.z0 == d.z1) || d.x0 > d.x1 || d.z0 > d.z1)
      fail(f, "a door must be an axis-aligned segment with x0<=x1, z0<=z1");
    if (!(d.Width() > 2 * 0.1 + kEps))
      fail(f, "a door must be wider than the agent (0.2 m)");
    if (!SegmentOnCellEdge(h.rooms[d.room_a].cell, d) ||
        !SegmentOnCellEdge(h.rooms[d.room_b].cell, d))
      fail(f, "the opening must lie on the wall shared by its two rooms");
  }
  const auto& catalog = ObjectCatalog();
  const int no = static_cast<int>(h.objects.size());
  for (int i = 0; i < no; ++i) {
    const Object& o = h.objects[i];
    const std::string f = "objects[" + std::to_string(i) + "]";
    if (o.type < 0 || o.type >= static_cast<int>(catalog.size()))
      fail(f + ".type", "unknown object type");
    if (o.room < 0 || o.room >= nr) fail(f + ".room", "no such room");
    if (o.quarter_turns < 0 || o.quarter_turns > 3)
      fail(f + ".quarter_turns", "expected 0, 1, 2 or 3");
    if (o.color < 0 || o.color >= kNumColors)
      fail(f + ".color", "unknown colour");
    if (!(o.width_m > 0 && o.height_m > 0 && o.depth_m > 0))
      fail(f + ".size", "sizes must be positive");
    if (o.base_y < 0 || o.TopY() > h.wall_height_m + kEps)
      fail(f + ".base_y", "the object must fit between floor and ceiling");
    if (!h.rooms[o.room].cell.Inflated(kEps).Contains(o.x, o.z))
      fail(f + ".room", "the object's centre is not inside its room");
    // Within its room's cell (walls included): no object spans the house.
    if (!h.rooms[o.room].cell.Inflated(h.wall_thickness_m + kEps).Contains(o.Footprint().x0,
                                                                            o.Footprint().z0) ||
        !h.rooms[o.room].cell.Inflated(h.wall_thickness_m + kEps).Contains(o.Footprint().x1,
                                                                            o.Footprint().z1))
      fail(f + ".size", "the object's footprint reaches beyond its room");
    if (o.support >= no || o.support == i || o.support < -1)
      fail(f + ".support", "must be -1 or the index of another object");
  }
  // Every room reachable through doors: agents, questions and plans assume
  // one connected house.
  if (!BuildRoomGraph(h).Connected())
    fail("doors", "not every room can be reached from rooms[0] through doors");
}

}  // namespace nmc::sim
