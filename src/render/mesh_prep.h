// One-time and per-step mesh work of the renderer that needs no GL: triangle
// order by arc length (so a run of consecutive triangles is one compact piece
// of wall), a coarse centreline from the mesh itself (to orient the wall),
// the bounds of those pieces, and vertex normals.
#ifndef COLONSIM_SRC_RENDER_MESH_PREP_H_
#define COLONSIM_SRC_RENDER_MESH_PREP_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "colonsim/geometry/colon.h"

namespace colonsim::render::internal {

// triangles sorted by the mean arc length of their vertices
struct ArcOrder {
  std::vector<uint32_t> indices;  // 3 per triangle, in arc order
  // rest centroid of the vertices in each arc bin (a centreline estimate)
  static constexpr float kBinMm = 10.0f;
  std::vector<Eigen::Vector3f> bin_centroid_mm;
  std::vector<uint8_t> bin_valid;
  float min_arc_mm = 0;
};

// `vertex_arc_mm` must have one entry per vertex
ArcOrder BuildArcOrder(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm);

// +1 if triangles wind counter-clockwise seen from outside (the Mesh
// contract), -1 if the other way, 0 if mixed (do not cull). Uses the arc
// bins when given (works for open tubes), else the signed volume.
int WallOrientation(const geometry::Mesh& mesh, const std::vector<float>& vertex_arc_mm,
                    const ArcOrder* order);

// the draw order in chunks of kChunkTriangles consecutive triangles (the last
// one shorter): the box bounding each chunk's vertices in `interleaved`
// (position + normal per vertex), one box per chunk
constexpr int kChunkTriangles = 64;
void BoundChunks(const std::vector<uint32_t>& indices, const std::vector<float>& interleaved,
                 std::vector<Eigen::AlignedBox3f>* boxes);

// writes interleaved position (3 floats) and area-weighted normal (3 floats)
// per vertex into `out` (6 * vertices floats)
void InterleavePositionsAndNormals(const std::vector<Eigen::Vector3f>& vertices_mm,
                                   const std::vector<Eigen::Vector3i>& triangles,
                                   std::vector<float>* out);

}  // namespace colonsim::render::internal

#endif  // COLONSIM_SRC_RENDER_MESH_PREP_H_
