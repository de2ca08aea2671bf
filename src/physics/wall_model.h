// Per-node constants of the wall, computed once from the colon model: rest
// positions, masses, rest-spring stiffness (anchored segments stiffer), the
// mesh edges that become Bullet links, and the nodes ordered by arc length so
// a patch around the capsule is one binary search. No Bullet here.
#ifndef COLONSIM_PHYSICS_WALL_MODEL_H_
#define COLONSIM_PHYSICS_WALL_MODEL_H_

#include <Eigen/Core>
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

  int size() const { return static_cast<int>(rest_mm.size()); }
  // positions k in by_arc whose arc lies in [lo, hi): [first, last)
  std::pair<int, int> ArcRange(double lo_mm, double hi_mm) const;
};

// how strongly a segment is anchored at arc s: 0 mobile .. 1 anchored (rectum,
// descending, splenic flexure, hepatic flexure, ascending), blended linearly
// over `blend_mm`; models without landmarks are mobile everywhere
double AnchorWeight(const geometry::ColonModel& model, double arc_mm, double blend_mm);

// throws colonsim::Error if the model lacks per-vertex data (FinalizeColon)
WallModel BuildWallModel(const geometry::ColonModel& model, const WallSpec& spec);

}  // namespace colonsim::physics

#endif  // COLONSIM_PHYSICS_WALL_MODEL_H_
