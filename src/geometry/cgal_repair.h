// The surface half of mesh intake, on CGAL's Polygon Mesh Processing and
// Surface Mesh Simplification; CGAL stays inside cgal_repair.cc.
#ifndef COLONSIM_GEOMETRY_CGAL_REPAIR_H_
#define COLONSIM_GEOMETRY_CGAL_REPAIR_H_

#include <string>

#include "colonsim/geometry/colon.h"
#include "colonsim/geometry/intake.h"

namespace colonsim::geometry::internal {

// orients `mesh` (welded, manifold edges) consistently, stitches coincident
// borders, keeps the largest connected piece, fills every hole up to
// `max_hole_mm` across (larger: colonsim::Error naming `path`), makes the
// normals point out of the enclosed lumen and, above `target_triangles`,
// simplifies it by edge collapse; fills the report's fields for those steps
void RepairSurface(Mesh& mesh, double max_hole_mm, int target_triangles, const std::string& path,
                   IntakeReport* report);

}  // namespace colonsim::geometry::internal

#endif  // COLONSIM_GEOMETRY_CGAL_REPAIR_H_
