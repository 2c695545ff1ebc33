// Where an expert path starts and ends: the target pose in front of an
// object, spawns far from it, and the T-k evaluation spawns.
#ifndef NMC_EXPERT_TARGETS_H_
#define NMC_EXPERT_TARGETS_H_

#include <vector>

#include "nmc/core/rng.h"
#include "nmc/env/env.h"
#include "nmc/expert/planner.h"

namespace nmc::expert {

struct TargetConfig {
  double near_m = 0.5;         // target positions within this of the
                               //   object's nearest free cells (0.25 m
                               //   left the cloned find-object policy
                               //   too close to tell when to stop)
  int max_candidates = 24;     // positions tried (spread over the near zone)
  int heading_window = 4;      // headings tried: +-this around facing it
  int coverage_size = 32;      // frame side of the coverage renders
  double spawn_quantile = 0.95;  // spawns among the farthest (1 - this)
  double goal_radius_m = 0.3;    // the path ends this close to the target
};

const FieldTable<TargetConfig>& TargetConfigFields();

struct TargetPose {
  sim::Pose pose;
  double coverage = 0;  // share of the frame's pixels showing the object
};

// The free pose (in object `object`'s room) within near_m of the free cells
// nearest the object, at the heading that maximises the object's pixel
// coverage (rendered instance mask). Returns false if no free pose near it
// sees the object.
bool FindTargetPose(const env::HouseWorld& world, int object,
                    const TargetConfig& config, TargetPose* out);

// Share of a coverage_size^2 render at `pose` that shows object `object`.
double ObjectCoverage(const env::HouseWorld& world, int object,
                      const sim::Pose& pose, int size);

// A spawn among the farthest (1 - spawn_quantile) of free cells by geodesic
// distance in `field` (unreachable cells excluded), with a random heading.
sim::Pose DrawSpawn(const sim::NavMap& nav, const sim::DistanceField& field,
                    const TargetConfig& config, Rng* rng);

// The pose k actions before the end of `path` (its last pose is the target;
// T-k is poses[size - 1 - k]), or the start if the path is shorter.
int SpawnIndexBeforeEnd(const ExpertPath& path, int k);

}  // namespace nmc::expert

#endif  // NMC_EXPERT_TARGETS_H_
