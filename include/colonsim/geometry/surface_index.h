// Fast inside tests against a closed wall whose vertices move: for each of
// the three axes, a 2-D grid over the other two holds the triangles whose rest
// bounding box covers each cell, so an axis-parallel ray from a point meets
// only the triangles of its cell. Built once per colon from the rest mesh.
#ifndef COLONSIM_GEOMETRY_SURFACE_INDEX_H_
#define COLONSIM_GEOMETRY_SURFACE_INDEX_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "colonsim/geometry/colon.h"

namespace colonsim::geometry {

class SurfaceIndex {
 public:
  // cell_mm: grid cell edge; a triangle displaced out of its rest cells is
  // missed, so callers test displaced triangles themselves (see Crossings)
  explicit SurfaceIndex(const Mesh& mesh, double cell_mm = 4.0);

  // crossings of the ray p + t e_axis (t > 0) with the indexed triangles at
  // `vertices` (the rest ones or a deformed copy), skipping those `skip`
  // says (may be empty)
  int Crossings(int axis, const Eigen::Vector3d& p, const std::vector<Eigen::Vector3f>& vertices,
                const std::function<bool(int triangle)>& skip) const;

  // majority vote over the three axis rays (robust to a ray through an
  // edge); for a closed surface at rest (or within its cells) exact
  bool Inside(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3f>& vertices) const;

  int triangles() const { return static_cast<int>(triangles_.size()); }

  // where the ray along `axis` for p starts: p moved a few tenths of a
  // micrometre across the ray, so that a ray from a round coordinate does not
  // run exactly through an edge of a model built on round coordinates (an
  // edge hit would count twice); callers testing triangles of their own use it
  static Eigen::Vector3d RayOrigin(int axis, const Eigen::Vector3d& p);

 private:
  struct Grid {
    int u = 0, v = 0;  // the two axes the grid spans
    Eigen::Vector2d origin = Eigen::Vector2d::Zero();
    int nu = 0, nv = 0;
    std::vector<uint32_t> start;    // cell c holds items[start[c] .. start[c + 1])
    std::vector<int32_t> items;     // triangle indices
  };
  std::vector<Eigen::Vector3i> triangles_;
  double cell_mm_;
  Grid grids_[3];
};

// whether the segment o -> o + d (t in [0, 1]), or with t in [0, inf) when
// `ray`, crosses the interior of triangle abc (Moller-Trumbore)
bool RayHitsTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c, bool ray);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_SURFACE_INDEX_H_
