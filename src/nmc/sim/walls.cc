#include "nmc/sim/walls.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace nmc::sim {

namespace {

constexpr double kEps = 1e-6;

// Room whose cell holds (x, z) strictly inside its open interior, or -1.
int RoomStrictlyAt(const House& h, double x, double z) {
  for (size_t i = 0; i < h.rooms.size(); ++i) {
    const Rect& c = h.rooms[i].cell;
    if (x > c.x0 && x < c.x1 && z > c.z0 && z < c.z1)
      return static_cast<int>(i);
  }
  return -1;
}

double SideHeight(const House& h, int room) {
  return room < 0 ? 0.0 : h.WallHeight(room);
}

struct Interval {
  double a, b;
  int neg, pos;
  bool door;
};

// Walls along one line (vertical: x = c, running along z; else z = c).
void WallsOnLine(const House& h, bool vertical, double c,
                 std::vector<WallBox>* out) {
  std::set<double> cuts;
  for (const Room& r : h.rooms) {
    const Rect& k = r.cell;
    if (vertical && (std::abs(k.x0 - c) < kEps || std::abs(k.x1 - c) < kEps)) {
      cuts.insert(k.z0);
      cuts.insert(k.z1);
    } else if (!vertical &&
               (std::abs(k.z0 - c) < kEps || std::abs(k.z1 - c) < kEps)) {
      cuts.insert(k.x0);
      cuts.insert(k.x1);
    }
  }
  std::vector<const Door*> doors;
  for (const Door& d : h.doors) {
    if (d.Vertical() != vertical) continue;
    if (std::abs((vertical ? d.x0 : d.z0) - c) > kEps) continue;
    doors.push_back(&d);
    cuts.insert(vertical ? d.z0 : d.x0);
    cuts.insert(vertical ? d.z1 : d.x1);
  }
  const std::vector<double> pts(cuts.begin(), cuts.end());
  std::vector<Interval> ivs;
  const double probe = 1e-4;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const double a = pts[i], b = pts[i + 1];
    if (b - a < kEps) continue;
    const double m = 0.5 * (a + b);
    const int neg = vertical ? RoomStrictlyAt(h, c - probe, m)
                             : RoomStrictlyAt(h, m, c - probe);
    const int pos = vertical ? RoomStrictlyAt(h, c + probe, m)
                             : RoomStrictlyAt(h, m, c + probe);
    if (neg == pos) continue;  // not a wall: same room or outside on both
    bool door = false;
    for (const Door* d : doors) {
      const double da = vertical ? d->z0 : d->x0, db = vertical ? d->z1 : d->x1;
      if (m > da && m < db) door = true;
    }
    // Merge with the previous interval when nothing changes between them.
    if (!ivs.empty() && std::abs(ivs.back().b - a) < kEps &&
        ivs.back().neg == neg && ivs.back().pos == pos && !ivs.back().door &&
        !door) {
      ivs.back().b = b;
    } else {
      ivs.push_back({a, b, neg, pos, door});
    }
  }
  const double t = 0.5 * h.wall_thickness_m;
  for (size_t i = 0; i < ivs.size(); ++i) {
    const Interval& iv = ivs[i];
    const double height = std::max(SideHeight(h, iv.neg), SideHeight(h, iv.pos));
    double a = iv.a, b = iv.b, y0 = 0;
    if (iv.door) {
      if (height <= h.door_height_m + kEps) continue;
      y0 = h.door_height_m;  // lintel
    } else {
      // Close the corners: reach half a wall past ends that are not a door
      // jamb, so that perpendicular walls meet without a gap.
      const bool door_before = i > 0 && ivs[i - 1].door &&
                               std::abs(ivs[i - 1].b - a) < kEps;
      const bool door_after = i + 1 < ivs.size() && ivs[i + 1].door &&
                              std::abs(ivs[i + 1].a - b) < kEps;
      if (!door_before) a -= t;
      if (!door_after) b += t;
    }
    WallBox w;
    w.vertical = vertical;
    w.footprint = vertical ? Rect{c - t, a, c + t, b} : Rect{a, c - t, b, c + t};
    w.y0 = y0;
    w.y1 = height;
    w.room_neg = iv.neg;
    w.room_pos = iv.pos;
    out->push_back(w);
  }
}

}  // namespace

std::vector<WallBox> BuildWalls(const House& house) {
  std::set<double> xs, zs;
  for (const Room& r : house.rooms) {
    xs.insert(r.cell.x0);
    xs.insert(r.cell.x1);
    zs.insert(r.cell.z0);
    zs.insert(r.cell.z1);
  }
  std::vector<WallBox> out;
  for (double x : xs) WallsOnLine(house, true, x, &out);
  for (double z : zs) WallsOnLine(house, false, z, &out);
  return out;
}

}  // namespace nmc::sim
