// Navigation: collision geometry, the agent's dynamics, the fine occupancy
// grid and geodesic distance fields on it.
#ifndef NMC_SIM_NAV_H_
#define NMC_SIM_NAV_H_

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "nmc/sim/agent.h"
#include "nmc/sim/house.h"

namespace nmc::sim {

// What a step did.
struct StepOutcome {
  Pose pose;              // pose after the step
  bool collided = false;  // a forward move was blocked; the agent stayed
};

// A geodesic distance field: metres from every grid cell to the target
// region (kUnreachable where no path exists).
struct DistanceField {
  static constexpr float kUnreachable = std::numeric_limits<float>::infinity();
  std::vector<float> metres;
};

// Collision and grid queries for one house and one agent body. Immutable
// after construction, so one NavMap is shared by every environment of the
// house across threads.
class NavMap {
 public:
  // `house` must outlive the NavMap.
  NavMap(const House& house, const AgentConfig& config);

  const House& house() const { return *house_; }
  const AgentConfig& config() const { return config_; }

  // True iff the body centred at (x, z) touches no wall or blocking object
  // and stands inside a room.
  bool IsFree(double x, double z) const;
  // True iff the straight move from (x0, z0) to (x1, z1) is free at
  // config.collision_samples evenly spaced points (and at its end).
  bool MoveFree(double x0, double z0, double x1, double z1) const;
  // Applies `action` to `pose` with House3D's dynamics: forward moves
  // step_m along the heading unless blocked (then stays and reports a
  // collision); turns change the heading by one step; stop does nothing.
  StepOutcome Step(const Pose& pose, int action) const;

  // The obstacles' footprints (walls and blocking objects), not inflated.
  const std::vector<Rect>& obstacles() const { return obstacles_; }

  // --- Occupancy grid ---------------------------------------------------
  // Cell (i, j) covers x in [x0 + i*cell, x0 + (i+1)*cell), same for z; it is
  // free iff IsFree at its centre.
  int grid_nx() const { return nx_; }
  int grid_nz() const { return nz_; }
  double grid_cell_m() const { return cell_; }
  double grid_x0() const { return gx0_; }
  double grid_z0() const { return gz0_; }
  bool CellFree(int i, int j) const { return free_[Index(i, j)] != 0; }
  int Index(int i, int j) const { return j * nx_ + i; }
  // Cell holding (x, z), clamped to the grid.
  void CellOf(double x, double z, int* i, int* j) const;
  void CellCenter(int i, int j, double* x, double* z) const;
  // Number of free cells.
  int NumFreeCells() const { return num_free_; }

  // Geodesic distance (metres) from every free cell to the nearest of
  // `target_cells` (grid indices), by Dijkstra over 16-connected moves on
  // free cells (error under 3% against the true shortest path).
  DistanceField DistanceTo(const std::vector<int>& target_cells) const;
  // House3D's connMap as EQA measures navigation distance: a 4-connected
  // breadth-first search over free cells from `target_cells`, each grid
  // step worth ConnMapMetresPerCell(). With the defaults, axis-aligned
  // travel counts 23% less and diagonal travel 9% more than its true
  // length; EQA's d0, dT and shaped rewards are in these units.
  DistanceField ConnMapTo(const std::vector<int>& target_cells) const;
  // EQA's move multiplier: step_m over the mean number of 4-connected grid
  // steps (|di| + |dj|) one forward move crosses, over every heading.
  double ConnMapMetresPerCell() const { return connmap_cell_m_; }
  // EQA's target region of an object: the free cells of its room within
  // the box of its footprint grown by the nearest such cell's distance plus
  // one cell (the free cells right around it). Empty if its room has no
  // free cell.
  std::vector<int> ObjectRegionCells(int object) const;
  // Metres from object `object`'s footprint to the nearest free cell of
  // its room (infinity if the room has none).
  double ObjectClearance(int object) const;
  // ConnMapTo(ObjectRegionCells(object)): EQA's distance to an object.
  DistanceField ConnMapToObject(int object) const {
    return ConnMapTo(ObjectRegionCells(object));
  }
  // Free cells within `radius_m` of the rectangle r (e.g. an object's
  // footprint), or inside it.
  std::vector<int> CellsNear(const Rect& r, double radius_m) const;
  // Free cells inside room `room`'s cell.
  std::vector<int> CellsInRoom(int room) const;
  // Distance-field value at (x, z): the cell's, or if that cell is blocked
  // (a pose right at the edge of the free space), the nearest free cell's
  // within 2 cells. kUnreachable if none.
  float Lookup(const DistanceField& field, double x, double z) const;

 private:
  const House* house_;
  AgentConfig config_;
  std::vector<Rect> obstacles_;
  // Obstacles bucketed on a coarse grid for IsFree.
  double bucket_m_ = 1.0;
  int bnx_ = 0, bnz_ = 0;
  double bx0_ = 0, bz0_ = 0;
  std::vector<std::vector<int>> buckets_;
  std::vector<std::vector<int>> bucket_rooms_;  // room cells over each bucket
  std::vector<Rect> room_cells_;
  // Fine grid.
  double cell_ = 0.05, gx0_ = 0, gz0_ = 0;
  double connmap_cell_m_ = 0.05;
  int nx_ = 0, nz_ = 0, num_free_ = 0;
  std::vector<uint8_t> free_;
  std::vector<uint8_t> safe_;  // every point of the cell is free
  std::vector<std::pair<double, double>> headings_;  // unit direction of each
};

// True iff an object of `house` blocks the body (its vertical extent
// overlaps [body_min_y_m, body_max_y_m]).
bool ObjectBlocks(const Object& o, const AgentConfig& config);

}  // namespace nmc::sim

#endif  // NMC_SIM_NAV_H_
