// Measures of a colon model, as `colonsim colons info` prints them.
#ifndef COLONSIM_GEOMETRY_STATS_H_
#define COLONSIM_GEOMETRY_STATS_H_

#include "colonsim/geometry/colon.h"

namespace colonsim::geometry {

struct ColonStats {
  double centerline_mm = 0;
  int acute_bends = 0;  // bends turning > 90 deg within a 40 mm window
  double radius_median_mm = 0;
  double radius_p10_mm = 0;
  double radius_p90_mm = 0;
  int vertices = 0;
  int triangles = 0;
  bool closed = false;  // every edge shared by exactly two triangles
};

ColonStats ComputeStats(const ColonModel& model);

// number of acute bends of a centreline (direction change over `window_mm`
// greater than `threshold_deg`); contiguous runs count once
int CountAcuteBends(const Centerline& c, double window_mm = 40.0, double threshold_deg = 90.0);

bool IsClosed(const Mesh& mesh);

// whether `p` is inside the closed surface of `mesh`'s triangles over
// `vertices` (the rest vertices or a deformed copy): ray-crossing parity along
// three skewed directions, majority vote (robust to a ray grazing an edge)
bool InsideSurface(const Mesh& mesh, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3d& p);

// the generalised winding number of `mesh`'s triangles over `vertices` about
// `p`: the sum of their signed solid angles / 4 pi. +-1 inside a closed
// surface, 0 outside, +-2 where a deformed wall has folded through another
// part of itself (parity calls such a place outside; it is still enclosed).
// The sign follows the faces' orientation.
double WindingNumber(const Mesh& mesh, const std::vector<Eigen::Vector3f>& vertices, const Eigen::Vector3d& p);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_STATS_H_
