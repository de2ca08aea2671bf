// One-time and per-step mesh work of the renderer that needs no GL: triangle
// order by arc length (so the nearby wall is one contiguous index range),
// a coarse centreline from the mesh itself (to tell which way the camera
// looks along the colon), wall orientation and vertex normals.
#ifndef COLONSIM_SRC_RENDER_MESH_PREP_H_
#define COLONSIM_SRC_RENDER_MESH_PREP_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "colonsim/geometry/colon.h"

namespace colonsim::render::internal {

// triangles sorted by the mean arc length of their vertices
struct ArcOrder {
  std::vector<uint32_t> indices;  // 3 per triangle, in arc order
  std::vector<float> triangle_arc_mm;  // ascending, one per triangle
  // rest centroid of the vertices in each arc bin (a centreline estimate)
  static constexpr float kBinMm = 10.0f;
  std::vector<Eigen::Vector3f> bin_centroid_mm;
  std::vector<uint8_t> bin_valid;
  float min_arc_mm = 0;

  // [first, first + count) triangles whose arc lies in [lo, hi]
  void Range(double lo_mm, double hi_mm, int* first, int* count) const;
  // unit direction of increasing arc near `arc_mm`; zero if unknown
  Eigen::Vector3f TangentAt(double arc_mm) const;
};

// `vertex_arc_mm` must have one entry per vertex
ArcOrder BuildArcOrder(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm);

// +1 if triangles wind counter-clockwise seen from outside (the Mesh
// contract), -1 if the other way, 0 if mixed (do not cull). Uses the arc
// bins when given (works for open tubes), else the signed volume.
int WallOrientation(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm,
                    const ArcOrder* order);

// writes interleaved position (3 floats) and area-weighted normal (3 floats)
// per vertex into `out` (6 * vertices floats)
void InterleavePositionsAndNormals(const std::vector<Eigen::Vector3f>& vertices_mm,
                                   const std::vector<Eigen::Vector3i>& triangles,
                                   std::vector<float>* out);

}  // namespace colonsim::render::internal

#endif  // COLONSIM_SRC_RENDER_MESH_PREP_H_
