#include "nmc/expert/targets.h"

#include <algorithm>
#include <cmath>

#include "nmc/core/check.h"

namespace nmc::expert {

const FieldTable<TargetConfig>& TargetConfigFields() {
  using C = TargetConfig;
  static const FieldTable<C> t =
      FieldTable<C>("TargetConfig", "target setting")
          .Real("near_m", &C::near_m, Range::Open(0, 3),
                "target positions within this of the object's nearest free cells, m")
          .Int("max_candidates", &C::max_candidates, 1, 100000, "positions tried")
          .Int("heading_window", &C::heading_window, 0, 360, "headings tried: +-this around facing it")
          .Int("coverage_size", &C::coverage_size, 8, 512, "frame side of the coverage renders")
          .Real("spawn_quantile", &C::spawn_quantile, Range::ClosedOpen(0, 1),
                "spawns among the farthest (1 - this)")
          .Real("goal_radius_m", &C::goal_radius_m, Range::Closed(0.05, 1),
                "the path ends this close to the target, m");
  return t;
}

double ObjectCoverage(const env::HouseWorld& world, int object,
                      const sim::Pose& pose, int size) {
  thread_local render::Frame frame;
  render::Camera cam = world.CameraAt(pose);
  cam.width = cam.height = size;
  render::Render(world.scene(), cam, render::kInstance, &frame);
  const uint16_t want = static_cast<uint16_t>(object + 1);
  int count = 0;
  for (uint16_t v : frame.instance) count += v == want;
  return static_cast<double>(count) / frame.instance.size();
}

bool FindTargetPose(const env::HouseWorld& world, int object,
                    const TargetConfig& cfg, TargetPose* out) {
  const sim::House& h = world.house();
  const sim::NavMap& nav = world.nav();
  NMC_CHECK(object >= 0 && object < static_cast<int>(h.objects.size()));
  const sim::Object& o = h.objects[object];
  // The zone: free cells of the object's room within near_m of the nearest
  // of them (an object on a table or behind another is approached as close
  // as the free space allows, as EQA measures from its nearest cells).
  const sim::Rect fp = o.Footprint();
  const double reach = nav.ObjectClearance(object) + cfg.near_m;
  std::vector<int> in_room;
  for (int c : nav.CellsInRoom(o.room)) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    if (fp.Distance(x, z) <= reach) in_room.push_back(c);
  }
  // Spread evenly over the zone.
  if (in_room.empty()) return false;
  std::vector<int> picks;
  const size_t stride = std::max<size_t>(1, in_room.size() / cfg.max_candidates);
  for (size_t i = 0; i < in_room.size(); i += stride) picks.push_back(in_room[i]);

  const int nh = world.config().num_headings;
  double best = -1;
  for (int c : picks) {
    double x, z;
    nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &x, &z);
    const double tx = std::clamp(x, fp.x0, fp.x1), tz = std::clamp(z, fp.z0, fp.z1);
    const double dx = (tx == x && tz == z) ? o.x - x : tx - x;
    const double dz = (tx == x && tz == z) ? o.z - z : tz - z;
    const int facing = sim::NearestHeading(dx, dz, nh);
    for (int d = -cfg.heading_window; d <= cfg.heading_window; ++d) {
      const sim::Pose pose{x, z, ((facing + d) % nh + nh) % nh};
      const double cov = ObjectCoverage(world, object, pose, cfg.coverage_size);
      if (cov > best) {
        best = cov;
        out->pose = pose;
        out->coverage = cov;
      }
    }
  }
  return best > 0;
}

sim::Pose DrawSpawn(const sim::NavMap& nav, const sim::DistanceField& field,
                    const TargetConfig& cfg, Rng* rng) {
  std::vector<std::pair<float, int>> cells;
  for (int c = 0; c < static_cast<int>(field.metres.size()); ++c)
    if (std::isfinite(field.metres[c])) cells.push_back({field.metres[c], c});
  NMC_CHECK_MSG(!cells.empty(), "no reachable cell for a spawn");
  std::sort(cells.begin(), cells.end());
  const int lo = std::min(static_cast<int>(cells.size()) - 1,
                          static_cast<int>(cells.size() * cfg.spawn_quantile));
  const int pick = rng->UniformInt(lo, static_cast<int>(cells.size()) - 1);
  sim::Pose p;
  const int c = cells[pick].second;
  nav.CellCenter(c % nav.grid_nx(), c / nav.grid_nx(), &p.x, &p.z);
  p.heading = rng->UniformInt(0, nav.config().num_headings - 1);
  return p;
}

int SpawnIndexBeforeEnd(const ExpertPath& path, int k) {
  return std::max(0, path.size() - 1 - k);
}

}  // namespace nmc::expert
