#include "nmc/sim/generator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <numeric>

#include "nmc/core/check.h"
#include "nmc/core/rng.h"
#include "nmc/sim/catalog.h"

namespace nmc::sim {

namespace {

using RT = RoomType;

constexpr double kSnapM = 0.1;  // floor-plan lattice
constexpr double kEps = 1e-9;

double Snap(double v) { return std::round(v / kSnapM) * kSnapM; }

// Drawn area range (m^2) and shape of each room type.
struct RoomSpec {
  double min_area, max_area;
};
RoomSpec SpecOf(RT t) {
  switch (t) {
    case RT::kLivingRoom: return {22, 34};
    case RT::kBedroom: return {12, 18};
    case RT::kKitchen: return {11, 17};
    case RT::kDiningRoom: return {12, 18};
    case RT::kBathroom: return {5.5, 8.5};
    case RT::kGym: return {12, 18};
    case RT::kGarage: return {20, 28};
    case RT::kBalcony: return {6, 9};
    case RT::kPatio: return {12, 20};
    case RT::kHallway: return {8, 13};
    case RT::kOffice: return {9, 13};
    case RT::kLaundryRoom: return {5.5, 8.5};
  }
  return {10, 15};
}

// Which room types may share a door. Bathrooms open off a hallway or a
// bedroom; garages, balconies and patios open from the rooms one expects.
bool DoorAllowed(RT a, RT b) {
  auto is = [&](RT x, RT y) {
    return (a == x && b == y) || (a == y && b == x);
  };
  if (a == b) return a == RT::kHallway;
  if (a == RT::kHallway || b == RT::kHallway) {
    const RT other = a == RT::kHallway ? b : a;
    return other != RT::kBalcony && other != RT::kPatio;
  }
  if (a == RT::kBathroom || b == RT::kBathroom) return is(RT::kBathroom, RT::kBedroom);
  if (a == RT::kBalcony || b == RT::kBalcony)
    return is(RT::kBalcony, RT::kLivingRoom) || is(RT::kBalcony, RT::kBedroom) ||
           is(RT::kBalcony, RT::kDiningRoom);
  if (a == RT::kPatio || b == RT::kPatio)
    return is(RT::kPatio, RT::kLivingRoom) || is(RT::kPatio, RT::kKitchen) ||
           is(RT::kPatio, RT::kDiningRoom);
  if (a == RT::kGarage || b == RT::kGarage)
    return is(RT::kGarage, RT::kKitchen) || is(RT::kGarage, RT::kLaundryRoom) ||
           is(RT::kGarage, RT::kGym);
  if (a == RT::kLaundryRoom || b == RT::kLaundryRoom)
    return is(RT::kLaundryRoom, RT::kKitchen);
  if (a == RT::kGym || b == RT::kGym) return is(RT::kGym, RT::kLivingRoom);
  if (a == RT::kOffice || b == RT::kOffice)
    return is(RT::kOffice, RT::kLivingRoom) || is(RT::kOffice, RT::kBedroom);
  if (a == RT::kBedroom || b == RT::kBedroom)
    return is(RT::kBedroom, RT::kLivingRoom);
  // Living, kitchen, dining: an open sequence of rooms.
  return true;
}

// Rooms that must touch the outside of the house.
bool NeedsPerimeter(RT t) {
  return t == RT::kGarage || t == RT::kBalcony || t == RT::kPatio;
}

// The multiset of room types for a house of n rooms.
std::vector<RT> DrawRoomTypes(int n, Rng* rng) {
  std::vector<RT> types = {RT::kLivingRoom, RT::kKitchen, RT::kBedroom};
  if (n >= 4) types.push_back(RT::kBathroom);
  if (n >= 6) types.push_back(RT::kHallway);
  const std::vector<RT> pool = {RT::kBedroom,    RT::kBathroom, RT::kDiningRoom,
                                RT::kOffice,     RT::kGym,      RT::kGarage,
                                RT::kBalcony,    RT::kPatio,    RT::kLaundryRoom,
                                RT::kHallway};
  const std::vector<double> weight = {2.2, 1.0, 1.8, 1.3, 1.0,
                                      1.1, 1.0, 1.0, 1.0, 0.6};
  const auto max_count = [](RT t) {
    return t == RT::kBedroom ? 3 : t == RT::kBathroom ? 2 : 1;
  };
  while (static_cast<int>(types.size()) < n) {
    std::vector<double> w = weight;
    for (size_t i = 0; i < pool.size(); ++i)
      if (std::count(types.begin(), types.end(), pool[i]) >= max_count(pool[i]))
        w[i] = 0;
    types.push_back(pool[rng->Categorical(w)]);
  }
  return types;
}

// Recursively slices `r` among rooms `ids` in proportion to their areas.
void Slice(const Rect& r, std::vector<int> ids, const std::vector<double>& area,
           Rng* rng, std::vector<Rect>* cells) {
  if (ids.size() == 1) {
    (*cells)[ids[0]] = r;
    return;
  }
  rng->Shuffle(&ids);
  // Best-balanced split point of this random order (with some randomness in
  // which near-balanced split wins), so that rooms end up in varied places.
  double total = 0;
  for (int i : ids) total += area[i];
  size_t best = 1;
  double best_score = 1e30, acc = 0;
  for (size_t k = 1; k < ids.size(); ++k) {
    acc += area[ids[k - 1]];
    const double score = std::abs(acc / total - 0.5) + 0.15 * rng->Uniform();
    if (score < best_score) {
      best_score = score;
      best = k;
    }
  }
  std::vector<int> a(ids.begin(), ids.begin() + best);
  std::vector<int> b(ids.begin() + best, ids.end());
  double sa = 0;
  for (int i : a) sa += area[i];
  const double frac = sa / total;
  Rect ra = r, rb = r;
  if (r.Width() >= r.Depth()) {
    const double x = Snap(r.x0 + frac * r.Width());
    ra.x1 = x;
    rb.x0 = x;
  } else {
    const double z = Snap(r.z0 + frac * r.Depth());
    ra.z1 = z;
    rb.z0 = z;
  }
  Slice(ra, a, area, rng, cells);
  Slice(rb, b, area, rng, cells);
}

// Shared wall segment of two cells: returns its length (0 if they only
// touch at a corner or not at all) and the segment.
double SharedEdge(const Rect& a, const Rect& b, Door* seg) {
  if (std::abs(a.x1 - b.x0) < kEps || std::abs(b.x1 - a.x0) < kEps) {
    const double x = std::abs(a.x1 - b.x0) < kEps ? a.x1 : a.x0;
    const double z0 = std::max(a.z0, b.z0), z1 = std::min(a.z1, b.z1);
    if (z1 - z0 <= 0) return 0;
    *seg = Door{-1, -1, x, z0, x, z1};
    return z1 - z0;
  }
  if (std::abs(a.z1 - b.z0) < kEps || std::abs(b.z1 - a.z0) < kEps) {
    const double z = std::abs(a.z1 - b.z0) < kEps ? a.z1 : a.z0;
    const double x0 = std::max(a.x0, b.x0), x1 = std::min(a.x1, b.x1);
    if (x1 - x0 <= 0) return 0;
    *seg = Door{-1, -1, x0, z, x1, z};
    return x1 - x0;
  }
  return 0;
}

struct Candidate {
  int a, b;
  Door seg;
};

// Tries one floor plan; returns false if it breaks a rule.
bool TryLayout(const GeneratorConfig& cfg, int n, Rng* rng, House* house) {
  const std::vector<RT> types = DrawRoomTypes(n, rng);
  std::vector<double> area(n);
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const RoomSpec s = SpecOf(types[i]);
    area[i] = rng->Uniform(s.min_area, s.max_area) * cfg.area_scale;
    total += area[i];
  }
  const double aspect = rng->Uniform(1.0, cfg.max_house_aspect);
  const double w = Snap(std::sqrt(total * aspect));
  const double d = Snap(total / w);
  std::vector<int> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  std::vector<Rect> cells(n);
  Slice({0, 0, w, d}, ids, area, rng, &cells);
  for (const Rect& c : cells) {
    const double lo = std::min(c.Width(), c.Depth());
    const double hi = std::max(c.Width(), c.Depth());
    if (lo < cfg.min_side_m || hi / lo > cfg.max_aspect) return false;
  }
  for (int i = 0; i < n; ++i)
    if (NeedsPerimeter(types[i])) {
      const Rect& c = cells[i];
      if (!(c.x0 < kEps || c.z0 < kEps || c.x1 > w - kEps || c.z1 > d - kEps))
        return false;
    }
  // Candidate doors between rooms that may share one and have wall enough.
  const double need = cfg.door_width_m + 2 * 0.35;
  std::vector<Candidate> cands;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      Door seg;
      if (SharedEdge(cells[i], cells[j], &seg) >= need &&
          DoorAllowed(types[i], types[j]))
        cands.push_back({i, j, seg});
    }
  // Random spanning tree (Kruskal on shuffled candidates), then a few
  // loop-closing doors; bathrooms, balconies and laundries stay dead ends.
  rng->Shuffle(&cands);
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) {
    return parent[x] == x ? x : parent[x] = find(parent[x]);
  };
  auto dead_end = [&](int r) {
    return types[r] == RT::kBathroom || types[r] == RT::kBalcony ||
           types[r] == RT::kLaundryRoom;
  };
  std::vector<int> degree(n, 0);
  std::vector<Candidate> chosen, rest;
  for (const Candidate& c : cands) {
    const int ra = find(c.a), rb = find(c.b);
    // Dead-end rooms get exactly one door: never a way through.
    if ((dead_end(c.a) && degree[c.a] > 0) || (dead_end(c.b) && degree[c.b] > 0))
      continue;
    if (ra != rb) {
      ++degree[c.a];
      ++degree[c.b];
      parent[ra] = rb;
      chosen.push_back(c);
    } else {
      rest.push_back(c);
    }
  }
  if (static_cast<int>(chosen.size()) != n - 1) return false;
  for (const Candidate& c : rest)
    if (!dead_end(c.a) && !dead_end(c.b) && rng->Bernoulli(cfg.extra_door_prob))
      chosen.push_back(c);

  house->rooms.clear();
  house->doors.clear();
  for (int i = 0; i < n; ++i) house->rooms.push_back({types[i], cells[i]});
  for (const Candidate& c : chosen) {
    Door door = c.seg;
    door.room_a = c.a;
    door.room_b = c.b;
    const double half = 0.5 * cfg.door_width_m;
    const double lo = (door.Vertical() ? door.z0 : door.x0) + 0.35 + half;
    const double hi = (door.Vertical() ? door.z1 : door.x1) - 0.35 - half;
    const double mid = std::round(rng->Uniform(lo, hi) / 0.05) * 0.05;
    const double m = std::clamp(mid, lo, hi);
    if (door.Vertical()) {
      door.z0 = m - half;
      door.z1 = m + half;
    } else {
      door.x0 = m - half;
      door.x1 = m + half;
    }
    house->doors.push_back(door);
  }
  return true;
}

// ---------------------------------------------------------------------------
// Object placement.

// A coarse free-space check for one room: are all its doorways mutually
// reachable and is every object in the room approachable? Conservative with
// respect to the agent (uses cfg.clearance_m >= the body radius).
class RoomSpace {
 public:
  RoomSpace(const House& h, int room, const GeneratorConfig& cfg)
      : house_(h), room_(room), cfg_(cfg), interior_(h.Interior(room)) {
    nx_ = std::max(1, static_cast<int>(interior_.Width() / kCell));
    nz_ = std::max(1, static_cast<int>(interior_.Depth() / kCell));
  }

  // Returns true iff, with `extra` also standing in the room, doorways are
  // connected and every object of the room (and `extra`) is approachable.
  bool Ok(const std::vector<Object>& objects, const Object* extra) const {
    std::vector<Rect> blockers;
    std::vector<Rect> targets;
    auto add = [&](const Object& o) {
      if (o.room != room_) return;
      targets.push_back(o.Footprint());
      if (o.base_y < 1.5 && o.TopY() > 0.1) blockers.push_back(o.Footprint());
    };
    for (const Object& o : objects) add(o);
    if (extra) add(*extra);
    std::vector<uint8_t> free(nx_ * nz_, 0);
    const double c = cfg_.clearance_m;
    for (int j = 0; j < nz_; ++j)
      for (int i = 0; i < nx_; ++i) {
        const double x = interior_.x0 + (i + 0.5) * interior_.Width() / nx_;
        const double z = interior_.z0 + (j + 0.5) * interior_.Depth() / nz_;
        bool ok = x - interior_.x0 >= c && interior_.x1 - x >= c &&
                  z - interior_.z0 >= c && interior_.z1 - z >= c;
        for (size_t k = 0; ok && k < blockers.size(); ++k)
          if (blockers[k].Distance(x, z) < c) ok = false;
        free[j * nx_ + i] = ok;
      }
    // Doorway cells: just inside each door.
    std::vector<int> door_cells;
    for (int d : house_.DoorsOf(room_)) {
      const Door& door = house_.doors[d];
      double x = door.CenterX(), z = door.CenterZ();
      const double inset = 0.5 * house_.wall_thickness_m + 0.3;
      if (door.Vertical())
        x += (interior_.CenterX() > x ? inset : -inset);
      else
        z += (interior_.CenterZ() > z ? inset : -inset);
      door_cells.push_back(CellIndex(x, z));
    }
    if (door_cells.empty()) return true;
    std::vector<uint8_t> seen(free.size(), 0);
    std::deque<int> q;
    if (!free[door_cells[0]]) return false;
    seen[door_cells[0]] = 1;
    q.push_back(door_cells[0]);
    while (!q.empty()) {
      const int cidx = q.front();
      q.pop_front();
      const int i = cidx % nx_, j = cidx / nx_;
      const int ni[4] = {i + 1, i - 1, i, i};
      const int nj[4] = {j, j, j + 1, j - 1};
      for (int k = 0; k < 4; ++k) {
        if (ni[k] < 0 || nj[k] < 0 || ni[k] >= nx_ || nj[k] >= nz_) continue;
        const int nc = nj[k] * nx_ + ni[k];
        if (free[nc] && !seen[nc]) {
          seen[nc] = 1;
          q.push_back(nc);
        }
      }
    }
    for (int dc : door_cells)
      if (!seen[dc]) return false;
    for (const Rect& t : targets) {
      bool reach = false;
      for (int k = 0; k < nx_ * nz_ && !reach; ++k) {
        if (!seen[k]) continue;
        const int i = k % nx_, j = k / nx_;
        const double x = interior_.x0 + (i + 0.5) * interior_.Width() / nx_;
        const double z = interior_.z0 + (j + 0.5) * interior_.Depth() / nz_;
        if (t.Distance(x, z) <= cfg_.approach_m) reach = true;
      }
      if (!reach) return false;
    }
    return true;
  }

 private:
  static constexpr double kCell = 0.1;
  int CellIndex(double x, double z) const {
    const int i = std::clamp(
        static_cast<int>((x - interior_.x0) / interior_.Width() * nx_), 0, nx_ - 1);
    const int j = std::clamp(
        static_cast<int>((z - interior_.z0) / interior_.Depth() * nz_), 0, nz_ - 1);
    return j * nx_ + i;
  }
  const House& house_;
  int room_;
  const GeneratorConfig& cfg_;
  Rect interior_;
  int nx_ = 1, nz_ = 1;
};

// Zones in front of the room's doorways where nothing may stand.
std::vector<Rect> DoorZones(const House& h, int room) {
  std::vector<Rect> zones;
  const Rect in = h.Interior(room);
  for (int d : h.DoorsOf(room)) {
    const Door& door = h.doors[d];
    const double depth = 1.0, pad = 0.3;
    Rect z;
    if (door.Vertical()) {
      const bool into_pos = in.CenterX() > door.x0;
      z = {into_pos ? door.x0 : door.x0 - depth, door.z0 - pad,
           into_pos ? door.x0 + depth : door.x0, door.z1 + pad};
    } else {
      const bool into_pos = in.CenterZ() > door.z0;
      z = {door.x0 - pad, into_pos ? door.z0 : door.z0 - depth, door.x1 + pad,
           into_pos ? door.z0 + depth : door.z0};
    }
    zones.push_back(z);
  }
  return zones;
}

bool Inside(const Rect& inner, const Rect& outer) {
  return inner.x0 >= outer.x0 - kEps && inner.x1 <= outer.x1 + kEps &&
         inner.z0 >= outer.z0 - kEps && inner.z1 <= outer.z1 + kEps;
}

// Wall side of a room interior: 0 north (z0), 1 south (z1), 2 west (x0),
// 3 east (x1); the quarter turn that faces into the room from it.
int TurnFacingIntoRoom(int side) {
  static const int kTurn[4] = {0, 2, 3, 1};
  return kTurn[side];
}

// Places `o` (size and type set) against wall `side` of interior `in`, its
// back `gap` from the wall, at fraction t along the wall.
void PutAgainstWall(const Rect& in, int side, double t, double gap, Object* o) {
  o->quarter_turns = TurnFacingIntoRoom(side);
  const Rect f0 = o->Footprint();
  const double hw = 0.5 * f0.Width(), hd = 0.5 * f0.Depth();
  switch (side) {
    case 0: o->z = in.z0 + hd + gap; o->x = in.x0 + hw + t * (in.Width() - 2 * hw); break;
    case 1: o->z = in.z1 - hd - gap; o->x = in.x0 + hw + t * (in.Width() - 2 * hw); break;
    case 2: o->x = in.x0 + hw + gap; o->z = in.z0 + hd + t * (in.Depth() - 2 * hd); break;
    default: o->x = in.x1 - hw - gap; o->z = in.z0 + hd + t * (in.Depth() - 2 * hd); break;
  }
}

class ObjectPlacer {
 public:
  ObjectPlacer(House* h, const GeneratorConfig& cfg, Rng* rng)
      : h_(h), cfg_(cfg), rng_(rng), catalog_(ObjectCatalog()) {}

  void PlaceRoom(int room) {
    const RT rt = h_->rooms[room].type;
    // Instances to place, in placement order: big floor objects first.
    std::vector<int> todo;
    for (int t = 0; t < static_cast<int>(catalog_.size()); ++t)
      for (const RoomPrior& p : catalog_[t].rooms) {
        if (p.room != rt) continue;
        if (!rng_->Bernoulli(std::min(1.0, p.probability * cfg_.object_density)))
          continue;
        const int count = rng_->UniformInt(1, std::max(1, p.max_count));
        for (int k = 0; k < count; ++k) todo.push_back(t);
      }
    auto order = [&](int t) {
      const ObjectTypeInfo& info = catalog_[t];
      const int rank = info.placement == Placement::kAgainstWall    ? 0
                       : info.placement == Placement::kFreeStanding ? 1
                       : info.placement == Placement::kCorner       ? 2
                       : info.placement == Placement::kWallMounted  ? 3
                                                                    : 4;
      return std::make_pair(rank, -info.width_m * info.depth_m);
    };
    std::stable_sort(todo.begin(), todo.end(),
                     [&](int a, int b) { return order(a) < order(b); });
    const RoomSpace space(*h_, room, cfg_);
    const std::vector<Rect> zones = DoorZones(*h_, room);
    for (int t : todo) Place(room, t, space, zones);
  }

 private:
  Object Draw(int room, int t) {
    const ObjectTypeInfo& info = catalog_[t];
    Object o;
    o.type = t;
    o.room = room;
    auto jitter = [&] { return 1.0 + rng_->Uniform(-1, 1) * info.size_jitter; };
    o.width_m = info.width_m * jitter();
    o.height_m = info.height_m * jitter();
    o.depth_m = info.depth_m * jitter();
    o.color = info.colors[rng_->UniformInt(0, static_cast<int>(info.colors.size()) - 1)];
    return o;
  }

  bool FloorSpotFree(const Object& o, const Rect& in,
                     const std::vector<Rect>& zones, bool blocks) const {
    const Rect f = o.Footprint();
    if (!Inside(f, in)) return false;
    if (blocks)
      for (const Rect& z : zones)
        if (f.Overlaps(z)) return false;
    for (const Object& other : h_->objects) {
      if (other.room != o.room || other.support >= 0) continue;
      // Rugs lie under furniture; everything else keeps its own spot.
      if (catalog_[other.type].height_m < 0.05 ||
          catalog_[o.type].height_m < 0.05)
        continue;
      const bool same_height =
          o.base_y < other.TopY() && other.base_y < o.TopY();
      if (same_height && f.Inflated(0.05).Overlaps(other.Footprint()))
        return false;
    }
    return true;
  }

  void Place(int room, int t, const RoomSpace& space,
             const std::vector<Rect>& zones) {
    const ObjectTypeInfo& info = catalog_[t];
    const Rect in = h_->Interior(room);
    const int kTries = 25;
    for (int attempt = 0; attempt < kTries; ++attempt) {
      Object o = Draw(room, t);
      switch (info.placement) {
        case Placement::kAgainstWall:
          PutAgainstWall(in, rng_->UniformInt(0, 3), rng_->Uniform(), 0.01, &o);
          break;
        case Placement::kWallMounted:
          PutAgainstWall(in, rng_->UniformInt(0, 3), rng_->Uniform(), 0.0, &o);
          o.base_y = info.mount_height_m;
          if (o.TopY() > h_->WallHeight(room) - 0.05) continue;
          break;
        case Placement::kCorner: {
          const int side = rng_->UniformInt(0, 3);
          PutAgainstWall(in, side, rng_->Bernoulli(0.5) ? 0.0 : 1.0, 0.02, &o);
          // Pull it off the perpendicular wall a little.
          const Rect f = o.Footprint();
          if (side < 2) o.x += (f.x0 - in.x0 < 0.05 ? 0.02 : -0.02);
          else o.z += (f.z0 - in.z0 < 0.05 ? 0.02 : -0.02);
          break;
        }
        case Placement::kFreeStanding: {
          o.quarter_turns = rng_->UniformInt(0, 3);
          const Rect f = o.Footprint();
          const double mx = 0.5 * f.Width() + 0.6, mz = 0.5 * f.Depth() + 0.6;
          if (in.Width() < 2 * mx || in.Depth() < 2 * mz) return;
          o.x = rng_->Uniform(in.x0 + mx, in.x1 - mx);
          o.z = rng_->Uniform(in.z0 + mz, in.z1 - mz);
          break;
        }
        case Placement::kOnSupport:
          if (PlaceOnSupport(&o)) {
            if (space.Ok(h_->objects, &o)) {
              h_->objects.push_back(o);
              return;
            }
          }
          continue;
      }
      if (o.TopY() > h_->wall_height_m - 0.02) continue;  // under the ceiling
      if (info.placement == Placement::kWallMounted) {
        if (!WallSpotFree(o, zones)) continue;
      } else if (!FloorSpotFree(o, in, zones, true)) {
        continue;
      }
      if (!space.Ok(h_->objects, &o)) continue;
      h_->objects.push_back(o);
      return;
    }
  }

  // Wall-mounted objects avoid doorways and anything standing in front of
  // them at their height.
  bool WallSpotFree(const Object& o, const std::vector<Rect>& zones) const {
    const Rect f = o.Footprint().Inflated(0.05);
    for (const Rect& z : zones)
      if (f.Overlaps(z)) return false;
    for (const Object& other : h_->objects) {
      if (other.room != o.room) continue;
      if (o.base_y < other.TopY() + 0.05 &&
          f.Overlaps(other.Footprint().Inflated(0.1)))
        return false;
    }
    return true;
  }

  bool PlaceOnSupport(Object* o) {
    std::vector<int> supports;
    for (size_t i = 0; i < h_->objects.size(); ++i) {
      const Object& s = h_->objects[i];
      if (s.room == o->room && s.support < 0 && catalog_[s.type].is_support &&
          s.TopY() + o->height_m < h_->WallHeight(o->room) - 0.1)
        supports.push_back(static_cast<int>(i));
    }
    if (supports.empty()) return false;
    const int si = supports[rng_->UniformInt(0, static_cast<int>(supports.size()) - 1)];
    const Object& s = h_->objects[si];
    o->quarter_turns = s.quarter_turns;
    o->base_y = s.TopY();
    o->support = si;
    const Rect top = s.Footprint().Inflated(-0.03);
    const Rect f = o->Footprint();
    const double hw = 0.5 * f.Width(), hd = 0.5 * f.Depth();
    if (top.Width() < 2 * hw || top.Depth() < 2 * hd) return false;
    o->x = rng_->Uniform(top.x0 + hw, top.x1 - hw);
    o->z = rng_->Uniform(top.z0 + hd, top.z1 - hd);
    const Rect nf = o->Footprint().Inflated(0.03);
    for (const Object& other : h_->objects)
      if (other.support == si && nf.Overlaps(other.Footprint())) return false;
    return true;
  }

  House* h_;
  const GeneratorConfig& cfg_;
  Rng* rng_;
  const std::vector<ObjectTypeInfo>& catalog_;
};

}  // namespace

const FieldTable<GeneratorConfig>& GeneratorConfigFields() {
  using C = GeneratorConfig;
  // Wall ranges are the ones the house validator accepts (doors are 2.1 m
  // high, so walls must be higher), so that a generated house always loads
  // again. 15 rooms: every room type up to its count (3 bedrooms, 2 baths).
  static const FieldTable<C> t =
      FieldTable<C>("GeneratorConfig", "generator setting")
          .Int("min_rooms", &C::min_rooms, 1, 15, "rooms per house, drawn uniformly from")
          .Int("max_rooms", &C::max_rooms, 1, 15, "  [min_rooms, max_rooms]")
          .Real("area_scale", &C::area_scale, Range::Open(0.3, 5), "multiplies every room's drawn area")
          .Real("max_aspect", &C::max_aspect, Range::Closed(1, 10), "longest/shortest side of a room")
          .Real("max_house_aspect", &C::max_house_aspect, Range::Closed(1, 4),
                "footprint aspect drawn from [1, this]")
          .Real("min_side_m", &C::min_side_m, Range::Closed(1, 20), "shortest side of any room cell, m")
          .Real("door_width_m", &C::door_width_m, Range::Open(0.5, 3), "opening width, m")
          .Real("extra_door_prob", &C::extra_door_prob, Range::Closed(0, 1),
                "chance of each loop-closing door")
          .Real("object_density", &C::object_density, Range::Closed(0, 5),
                "multiplies every room prior")
          .Real("wall_height_m", &C::wall_height_m, Range::Closed(2.2, 9.9), "wall height, m")
          .Real("wall_thickness_m", &C::wall_thickness_m, Range::Closed(0.01, 0.5),
                "wall thickness, m")
          .Real("clearance_m", &C::clearance_m, Range::Closed(0, 2),
                "body radius + margin used while placing, m")
          .Real("approach_m", &C::approach_m, Range::Closed(0, 3),
                "a free spot this close to each object, m")
          .Int("max_layout_attempts", &C::max_layout_attempts, 1, 100000,
               "floor plans tried before giving up (then a room fewer)")
          .Check([](const C& c, const FieldTable<C>::FailFn& fail) {
            if (c.min_rooms > c.max_rooms) fail("", "expected 1 <= min_rooms <= max_rooms <= 15");
          });
  return t;
}

GeneratorConfig GeneratorConfigFromJson(const JsonReader& r) {
  return GeneratorConfigFields().FromJson(r);
}
Json GeneratorConfigToJson(const GeneratorConfig& c) { return GeneratorConfigFields().ToJson(c); }

House GenerateHouse(uint64_t seed, const GeneratorConfig& config) {
  Rng rng(DeriveSeed(seed, 0x4005E));
  House h;
  h.seed = seed;
  h.name = "house_" + std::to_string(seed);
  h.wall_height_m = config.wall_height_m;
  h.wall_thickness_m = config.wall_thickness_m;
  // The room count is drawn once; only if no plan of that size works within
  // the attempts does the house get a room fewer.
  int n = rng.UniformInt(config.min_rooms, config.max_rooms);
  bool ok = false;
  for (; n >= config.min_rooms && !ok; --n)
    for (int attempt = 0; attempt < config.max_layout_attempts && !ok; ++attempt)
      ok = TryLayout(config, n, &rng, &h);
  NMC_CHECK_MSG(ok, "no valid floor plan for seed " << seed << " in "
                                                    << config.max_layout_attempts
                                                    << " attempts");
  // Shift so that the house starts at the origin (it already does) and
  // place objects room by room.
  ObjectPlacer placer(&h, config, &rng);
  for (int r = 0; r < static_cast<int>(h.rooms.size()); ++r) placer.PlaceRoom(r);
  return h;
}

}  // namespace nmc::sim
