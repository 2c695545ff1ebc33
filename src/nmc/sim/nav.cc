#include "nmc/sim/nav.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "nmc/core/check.h"
#include "nmc/sim/walls.h"

namespace nmc::sim {

bool ObjectBlocks(const Object& o, const AgentConfig& config) {
  return o.base_y < config.body_max_y_m && o.TopY() > config.body_min_y_m;
}

NavMap::NavMap(const House& house, const AgentConfig& config)
    : house_(&house), config_(config) {
  for (const WallBox& w : BuildWalls(house)) {
    // Lintels hang above the body; only walls from the floor block.
    if (w.y0 < config.body_max_y_m) obstacles_.push_back(w.footprint);
  }
  for (const Object& o : house.objects)
    if (ObjectBlocks(o, config)) obstacles_.push_back(o.Footprint());
  for (const Room& r : house.rooms) room_cells_.push_back(r.cell);

  const Rect b = house.Bounds();
  bx0_ = b.x0 - 1;
  bz0_ = b.z0 - 1;
  bnx_ = static_cast<int>(std::ceil((b.Width() + 2) / bucket_m_)) + 1;
  bnz_ = static_cast<int>(std::ceil((b.Depth() + 2) / bucket_m_)) + 1;
  buckets_.resize(static_cast<size_t>(bnx_) * bnz_);
  const double r = config.radius_m;
  bucket_rooms_.resize(buckets_.size());
  for (size_t k = 0; k < room_cells_.size(); ++k) {
    const Rect& c = room_cells_[k];
    const int i0 = std::max(0, static_cast<int>((c.x0 - bx0_) / bucket_m_));
    const int i1 = std::min(bnx_ - 1, static_cast<int>((c.x1 - bx0_) / bucket_m_));
    const int j0 = std::max(0, static_cast<int>((c.z0 - bz0_) / bucket_m_));
    const int j1 = std::min(bnz_ - 1, static_cast<int>((c.z1 - bz0_) / bucket_m_));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        bucket_rooms_[j * bnx_ + i].push_back(static_cast<int>(k));
  }
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const Rect& o = obstacles_[k];
    const int i0 = std::max(0, static_cast<int>((o.x0 - r - bx0_) / bucket_m_));
    const int i1 = std::min(bnx_ - 1, static_cast<int>((o.x1 + r - bx0_) / bucket_m_));
    const int j0 = std::max(0, static_cast<int>((o.z0 - r - bz0_) / bucket_m_));
    const int j1 = std::min(bnz_ - 1, static_cast<int>((o.z1 + r - bz0_) / bucket_m_));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        buckets_[j * bnx_ + i].push_back(static_cast<int>(k));
  }

  cell_ = config.grid_cell_m;
  gx0_ = b.x0;
  gz0_ = b.z0;
  nx_ = static_cast<int>(std::ceil(b.Width() / cell_));
  nz_ = static_cast<int>(std::ceil(b.Depth() / cell_));
  free_.assign(static_cast<size_t>(nx_) * nz_, 0);
  for (int j = 0; j < nz_; ++j)
    for (int i = 0; i < nx_; ++i) {
      double x, z;
      CellCenter(i, j, &x, &z);
      if (IsFree(x, z)) {
        free_[Index(i, j)] = 1;
        ++num_free_;
      }
    }
  // Cells every point of which is free: inside one room cell and at least
  // the body radius from every obstacle that could reach them (those in the
  // buckets of their corners). IsFree answers for them without geometry.
  safe_.assign(free_.size(), 0);
  const double half_diag = cell_ * std::sqrt(0.5), eps = 1e-6;
  for (int j = 0; j < nz_; ++j)
    for (int i = 0; i < nx_; ++i) {
      if (!free_[Index(i, j)]) continue;
      const Rect sq = Rect{gx0_ + i * cell_, gz0_ + j * cell_, gx0_ + (i + 1) * cell_,
                           gz0_ + (j + 1) * cell_}.Inflated(eps);
      bool inside = false;
      for (const Rect& c : room_cells_)
        inside |= c.x0 <= sq.x0 && c.z0 <= sq.z0 && c.x1 >= sq.x1 && c.z1 >= sq.z1;
      if (!inside) continue;
      const int bi0 = static_cast<int>((sq.x0 - bx0_) / bucket_m_);
      const int bi1 = static_cast<int>((sq.x1 - bx0_) / bucket_m_);
      const int bj0 = static_cast<int>((sq.z0 - bz0_) / bucket_m_);
      const int bj1 = static_cast<int>((sq.z1 - bz0_) / bucket_m_);
      if (bi0 < 0 || bj0 < 0 || bi1 >= bnx_ || bj1 >= bnz_) continue;
      bool clear = true;
      for (int bj = bj0; bj <= bj1 && clear; ++bj)
        for (int bi = bi0; bi <= bi1 && clear; ++bi)
          for (int k : buckets_[bj * bnx_ + bi])
            if (obstacles_[k].Distance(sq.CenterX(), sq.CenterZ()) < r + half_diag + eps) {
              clear = false;
              break;
            }
      safe_[Index(i, j)] = clear;
    }
  // The heading table, and EQA's move multiplier from where a forward move
  // starting at a cell centre lands, for every heading.
  double cells = 0;
  for (int h = 0; h < config.num_headings; ++h) {
    double dx, dz;
    HeadingDirection(h, config.num_headings, &dx, &dz);
    headings_.push_back({dx, dz});
    cells += std::abs(std::floor(0.5 + dx * config.step_m / cell_)) +
             std::abs(std::floor(0.5 + dz * config.step_m / cell_));
  }
  connmap_cell_m_ = cells > 0 ? config.step_m * config.num_headings / cells : cell_;
}

bool NavMap::IsFree(double x, double z) const {
  if (!safe_.empty()) {
    const double fi = std::floor((x - gx0_) / cell_), fj = std::floor((z - gz0_) / cell_);
    if (fi >= 0 && fj >= 0 && fi < nx_ && fj < nz_ &&
        safe_[Index(static_cast<int>(fi), static_cast<int>(fj))])
      return true;
  }
  if (!(x >= bx0_ && z >= bz0_)) return false;  // also rejects NaN
  // Compared as doubles: a huge or infinite coordinate would overflow the
  // int conversion.
  const double fi = (x - bx0_) / bucket_m_, fj = (z - bz0_) / bucket_m_;
  if (!(fi < bnx_ && fj < bnz_)) return false;
  const int i = static_cast<int>(fi);
  const int j = static_cast<int>(fj);
  bool in_room = false;
  for (int k : bucket_rooms_[j * bnx_ + i])
    if (room_cells_[k].Contains(x, z)) {
      in_room = true;
      break;
    }
  if (!in_room) return false;
  const double r = config_.radius_m;
  for (int k : buckets_[j * bnx_ + i])
    if (obstacles_[k].Distance(x, z) < r) return false;
  return true;
}

bool NavMap::MoveFree(double x0, double z0, double x1, double z1) const {
  const int n = std::max(1, config_.collision_samples);
  for (int s = 1; s <= n; ++s) {
    const double t = static_cast<double>(s) / n;
    if (!IsFree(x0 + (x1 - x0) * t, z0 + (z1 - z0) * t)) return false;
  }
  return true;
}

StepOutcome NavMap::Step(const Pose& pose, int action) const {
  StepOutcome out;
  out.pose = pose;
  const int nh = config_.num_headings;
  switch (action) {
    case kForward: {
      NMC_CHECK(pose.heading >= 0 && pose.heading < nh);
      const auto [dx, dz] = headings_[pose.heading];
      const double x1 = pose.x + dx * config_.step_m;
      const double z1 = pose.z + dz * config_.step_m;
      if (MoveFree(pose.x, pose.z, x1, z1)) {
        out.pose.x = x1;
        out.pose.z = z1;
      } else {
        out.collided = true;
      }
      break;
    }
    case kTurnLeft:
      out.pose.heading = (pose.heading + nh - 1) % nh;
      break;
    case kTurnRight:
      out.pose.heading = (pose.heading + 1) % nh;
      break;
    case kStop:
      break;
    default:
      NMC_CHECK_MSG(false, "unknown action " << action);
  }
  return out;
}

void NavMap::CellOf(double x, double z, int* i, int* j) const {
  // Clamped as doubles (a huge coordinate would overflow the int; NaN
  // goes to cell 0).
  auto clamp = [](double v, int n) {
    if (!(v >= 0)) return 0;
    return v >= n - 1 ? n - 1 : static_cast<int>(v);
  };
  *i = clamp(std::floor((x - gx0_) / cell_), nx_);
  *j = clamp(std::floor((z - gz0_) / cell_), nz_);
}

void NavMap::CellCenter(int i, int j, double* x, double* z) const {
  *x = gx0_ + (i + 0.5) * cell_;
  *z = gz0_ + (j + 0.5) * cell_;
}

namespace {
// 16-connected moves: the 8 king moves and the 8 knight moves. A move is
// allowed when the cells its straight segment crosses are free.
struct Move {
  int di, dj;
  float len;
};
const Move kMoves[16] = {
    {1, 0, 1.f},  {-1, 0, 1.f}, {0, 1, 1.f},  {0, -1, 1.f},
    {1, 1, 1.41421356f},  {1, -1, 1.41421356f},
    {-1, 1, 1.41421356f}, {-1, -1, 1.41421356f},
    {1, 2, 2.23606798f},  {2, 1, 2.23606798f},  {-1, 2, 2.23606798f},
    {-2, 1, 2.23606798f}, {1, -2, 2.23606798f}, {2, -1, 2.23606798f},
    {-1, -2, 2.23606798f}, {-2, -1, 2.23606798f}};
}  // namespace

DistanceField NavMap::DistanceTo(const std::vector<int>& target_cells) const {
  DistanceField f;
  f.metres.assign(free_.size(), DistanceField::kUnreachable);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (int c : target_cells) {
    NMC_CHECK(c >= 0 && c < static_cast<int>(free_.size()));
    if (!free_[c] || f.metres[c] == 0) continue;
    f.metres[c] = 0;
    pq.push({0.f, c});
  }
  auto free_at = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < nx_ && j < nz_ && free_[j * nx_ + i];
  };
  while (!pq.empty()) {
    const auto [d, c] = pq.top();
    pq.pop();
    if (d > f.metres[c]) continue;
    const int i = c % nx_, j = c / nx_;
    for (const Move& m : kMoves) {
      const int ni = i + m.di, nj = j + m.dj;
      if (!free_at(ni, nj)) continue;
      if (m.di != 0 && m.dj != 0) {
        // Diagonal and knight moves must not cut a blocked corner.
        if (std::abs(m.di) + std::abs(m.dj) == 2) {
          if (!free_at(i + m.di, j) || !free_at(i, j + m.dj)) continue;
        } else if (std::abs(m.di) == 2) {
          if (!free_at(i + m.di / 2, j) || !free_at(i + m.di / 2, j + m.dj))
            continue;
        } else {
          if (!free_at(i, j + m.dj / 2) || !free_at(i + m.di, j + m.dj / 2))
            continue;
        }
      }
      const int nc = nj * nx_ + ni;
      const float nd = d + m.len * static_cast<float>(cell_);
      if (nd < f.metres[nc]) {
        f.metres[nc] = nd;
        pq.push({nd, nc});
      }
    }
  }
  return f;
}

DistanceField NavMap::ConnMapTo(const std::vector<int>& target_cells) const {
  DistanceField f;
  f.metres.assign(free_.size(), DistanceField::kUnreachable);
  std::vector<int> steps(free_.size(), -1);
  std::vector<int> queue;
  queue.reserve(free_.size());
  for (int c : target_cells) {
    NMC_CHECK(c >= 0 && c < static_cast<int>(free_.size()));
    if (!free_[c] || steps[c] == 0) continue;
    steps[c] = 0;
    queue.push_back(c);
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head];
    const int i = c % nx_, j = c / nx_;
    const int next[4][2] = {{i + 1, j}, {i - 1, j}, {i, j + 1}, {i, j - 1}};
    for (const auto& n : next) {
      if (n[0] < 0 || n[1] < 0 || n[0] >= nx_ || n[1] >= nz_) continue;
      const int nc = Index(n[0], n[1]);
      if (!free_[nc] || steps[nc] >= 0) continue;
      steps[nc] = steps[c] + 1;
      queue.push_back(nc);
    }
  }
  for (int c : queue) f.metres[c] = static_cast<float>(steps[c] * connmap_cell_m_);
  return f;
}

double NavMap::ObjectClearance(int object) const {
  NMC_CHECK(object >= 0 && object < static_cast<int>(house_->objects.size()));
  const Object& o = house_->objects[object];
  const Rect fp = o.Footprint();
  double nearest = std::numeric_limits<double>::infinity();
  for (int c : CellsInRoom(o.room)) {
    double x, z;
    CellCenter(c % nx_, c / nx_, &x, &z);
    nearest = std::min(nearest, fp.Distance(x, z));
  }
  return nearest;
}

std::vector<int> NavMap::ObjectRegionCells(int object) const {
  NMC_CHECK(object >= 0 && object < static_cast<int>(house_->objects.size()));
  const Object& o = house_->objects[object];
  const Rect fp = o.Footprint();
  const std::vector<int> room = CellsInRoom(o.room);
  // Chebyshev distance (in cells) from a cell centre to the footprint box.
  auto box_cells = [&](int c) {
    double x, z;
    CellCenter(c % nx_, c / nx_, &x, &z);
    const double dx = std::max({fp.x0 - x, 0.0, x - fp.x1});
    const double dz = std::max({fp.z0 - z, 0.0, z - fp.z1});
    return std::max(dx, dz) / cell_;
  };
  std::vector<int> out;
  if (room.empty()) return out;
  const double margin = std::ceil(ObjectClearance(object) / cell_) + 1;
  for (int c : room)
    if (box_cells(c) <= margin) out.push_back(c);
  return out;
}

std::vector<int> NavMap::CellsNear(const Rect& r, double radius_m) const {
  std::vector<int> out;
  int i0, j0, i1, j1;
  CellOf(r.x0 - radius_m, r.z0 - radius_m, &i0, &j0);
  CellOf(r.x1 + radius_m, r.z1 + radius_m, &i1, &j1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      if (!free_[Index(i, j)]) continue;
      double x, z;
      CellCenter(i, j, &x, &z);
      if (r.Distance(x, z) <= radius_m) out.push_back(Index(i, j));
    }
  return out;
}

std::vector<int> NavMap::CellsInRoom(int room) const {
  NMC_CHECK(room >= 0 && room < static_cast<int>(room_cells_.size()));
  std::vector<int> out;
  const Rect& c = room_cells_[room];
  int i0, j0, i1, j1;
  CellOf(c.x0, c.z0, &i0, &j0);
  CellOf(c.x1, c.z1, &i1, &j1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      double x, z;
      CellCenter(i, j, &x, &z);
      if (free_[Index(i, j)] && house_->RoomAt(x, z) == room)
        out.push_back(Index(i, j));
    }
  return out;
}

float NavMap::Lookup(const DistanceField& field, double x, double z) const {
  int i, j;
  CellOf(x, z, &i, &j);
  if (free_[Index(i, j)]) return field.metres[Index(i, j)];
  float best = DistanceField::kUnreachable;
  double best_d2 = 1e30;
  for (int dj = -2; dj <= 2; ++dj)
    for (int di = -2; di <= 2; ++di) {
      const int ni = i + di, nj = j + dj;
      if (ni < 0 || nj < 0 || ni >= nx_ || nj >= nz_) continue;
      if (!free_[Index(ni, nj)]) continue;
      double cx, cz;
      CellCenter(ni, nj, &cx, &cz);
      const double d2 = (cx - x) * (cx - x) + (cz - z) * (cz - z);
      if (d2 < best_d2) {
        best_d2 = d2;
        best = field.metres[Index(ni, nj)] + static_cast<float>(std::sqrt(d2));
      }
    }
  return best;
}

}  // namespace nmc::sim
