// Per-node constants of the wall, computed once from the colon model: rest
// positions, masses, rest-spring stiffness (anchored segments stiffer), the
// mesh edges that become Bullet links, and the nodes ordered by arc length so
// a patch around the capsule is one binary search. No Bullet here.
#ifndef COLONSIM_PHYSICS_WALL_MODEL_H_
#define COLONSIM_PHYSICS_WALL_MODEL_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "colonsim/geometry/colon.h"
#include "colonsim/physics/world_types.h"

namespace colonsim::physics {

// Bullet runs in millimetres, kilograms and seconds: its force unit is the
// millinewton, its torque unit the micronewton metre (1e-3 N mm)
inline constexpr double kNewton = 1000.0;

struct WallModel {
  std::vector<Eigen::Vector3d> rest_mm;
  std::vector<double> mass_kg;            // 0 for vertices on no triangle (never simulated)
  std::vector<double> omega2;             // rest spring stiffness / mass, 1/s^2
  std::vector<double> arc_mm;
  std::vector<std::pair<int, int>> edges;  // unique mesh edges, i < j
  std::vector<std::vector<int>> node_edges;  // edges touching each node
  std::vector<int> by_arc;                // node indices sorted by arc (ties by index)
  std::vector<double> sorted_arc_mm;      // arc_mm[by_arc[k]]

  // rest positions binned in a uniform grid (cell grid_cell_mm), for the
  // nodes near a point whatever their arc
  double grid_cell_mm = 15;
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3i grid_size = Eigen::Vector3i::Ones();
  std::vector<int> grid_start;  // cell c holds grid_nodes[grid_start[c] .. grid_start[c + 1])
  std::vector<int> grid_nodes;

  int size() const { return static_cast<int>(rest_mm.size()); }
  // calls f(node) for every node whose rest position lies within radius of p
  template <class F>
  void ForNodesNear(const Eigen::Vector3d& p, double radius_mm, F&& f) const {
    const Eigen::Vector3d lo = (p - grid_origin).array() / grid_cell_mm - radius_mm / grid_cell_mm;
    const Eigen::Vector3d hi = (p - grid_origin).array() / grid_cell_mm + radius_mm / grid_cell_mm;
    Eigen::Vector3i a, b;
    for (int k = 0; k < 3; ++k) {
      a[k] = std::max(0, static_cast<int>(std::floor(lo[k])));
      b[k] = std::min(grid_size[k] - 1, static_cast<int>(std::floor(hi[k])));
    }
    const double r2 = radius_mm * radius_mm;
    for (int x = a[0]; x <= b[0]; ++x)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int z = a[2]; z <= b[2]; ++z) {
          const int c = (x * grid_size[1] + y) * grid_size[2] + z;
          for (int i = grid_start[c]; i < grid_start[c + 1]; ++i)
            if ((rest_mm[grid_nodes[i]] - p).squaredNorm() <= r2) f(grid_nodes[i]);
        }
  }
  // positions k in by_arc whose arc lies in [lo, hi): [first, last)
  std::pair<int, int> ArcRange(double lo_mm, double hi_mm) const;
};

// how strongly a segment is anchored at arc s: 0 mobile .. 1 anchored (rectum,
// descending, splenic flexure, hepatic flexure, ascending; past its first
// 60 mm a splenic flexure segment is the mobile transverse colon), blended
// linearly over `blend_mm`; models without landmarks are mobile everywhere
double AnchorWeight(const geometry::ColonModel& model, double arc_mm, double blend_mm);

// throws colonsim::Error if the model lacks per-vertex data (FinalizeColon)
WallModel BuildWallModel(const geometry::ColonModel& model, const WallSpec& spec);

}  // namespace colonsim::physics

#endif  // COLONSIM_PHYSICS_WALL_MODEL_H_
