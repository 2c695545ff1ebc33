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
}

bool NavMap::IsFree(double x, double z) const {
  bool in_room = false;
  for (const Rect& c : room_cells_)
    if (c.Contains(x, z)) {
      in_room = true;
      break;
    }
  if (!in_room) return false;
  const int i = static_cast<int>((x - bx0_) / bucket_m_);
  const int j = static_cast<int>((z - bz0_) / bucket_m_);
  if (i < 0 || j < 0 || i >= bnx_ || j >= bnz_) return false;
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
      double dx, dz;
      HeadingDirection(pose.heading, nh, &dx, &dz);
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
  *i = std::clamp(static_cast<int>(std::floor((x - gx0_) / cell_)), 0, nx_ - 1);
  *j = std::clamp(static_cast<int>(std::floor((z - gz0_) / cell_)), 0, nz_ - 1);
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
