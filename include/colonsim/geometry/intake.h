// Mesh intake: turns the surface a user brings (an STL triangle soup, a
// segmentation with seams and holes) into one closed, consistently oriented
// wall that the physics, the camera and the inside tests can trust, at a
// triangle density that keeps the world's cost independent of the input's.
#ifndef COLONSIM_GEOMETRY_INTAKE_H_
#define COLONSIM_GEOMETRY_INTAKE_H_

#include <string>

#include "colonsim/geometry/colon.h"

namespace colonsim::geometry {

struct IntakeConfig {
  double weld_tolerance_mm = 1e-3;      // mm, vertices this close are one vertex (ours; STL soups repeat them bitwise)
  double max_hole_diameter_mm = 60;     // mm, larger holes are refused (ours; an open end of the lumen is ~50 mm)
  double max_triangles_per_mm = 20;     // per mm of centreline; denser meshes are simplified (ours; C0-C3 have 16)
  bool operator==(const IntakeConfig&) const = default;
};

// what intake did, as `colonsim colons info` prints it
struct IntakeReport {
  int input_vertices = 0;
  int input_triangles = 0;
  int welded_vertices = 0;         // vertices merged into a coincident one
  int degenerate_dropped = 0;      // triangles with a repeated vertex or no area
  int duplicate_dropped = 0;       // triangles over the same three vertices as another
  int non_manifold_dropped = 0;    // triangles on edges shared by more than two
  int reoriented = 0;              // triangles turned to agree with their neighbours
  int stitched_edges = 0;          // coincident border edges joined
  int holes_filled = 0;
  double largest_hole_mm = 0;      // diameter (bounding-box diagonal) of the largest hole filled
  int components_dropped = 0;      // pieces apart from the wall
  int component_triangles_dropped = 0;
  int simplified_from = 0;         // triangles before simplification (0: not simplified)
  bool closed = false;             // after repair: every edge shared by exactly two triangles
  int vertices = 0;
  int triangles = 0;
};

// repairs `soup` in place (see the file comment); the lumen becomes the
// enclosed volume (outward normals, as colon.h says). `path` names the file in
// errors. Throws colonsim::Error if no usable wall can be made of it.
IntakeReport RepairMesh(Mesh& soup, double centerline_mm, const IntakeConfig& config, const std::string& path);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_INTAKE_H_
