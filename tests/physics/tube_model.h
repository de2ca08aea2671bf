// Small inline colon models for the physics tests: a closed tube of rings
// swept along a polyline centreline, with optional landmarks.
#ifndef COLONSIM_TESTS_PHYSICS_TUBE_MODEL_H_
#define COLONSIM_TESTS_PHYSICS_TUBE_MODEL_H_

#include <Eigen/Core>
#include <vector>

#include "colonsim/geometry/colon.h"
#include "colonsim/physics/world.h"

namespace colonsim::physics::testing {

// a tube of `radius_mm` along the polyline `path_mm`, rings every
// `ring_step_mm` of `ring_vertices` each, both ends capped; finalized
geometry::ColonModel Tube(const std::vector<Eigen::Vector3d>& path_mm, double radius_mm,
                          double ring_step_mm = 4.0, int ring_vertices = 24);
// a straight tube along +x
geometry::ColonModel StraightTube(double length_mm, double radius_mm);
// a C3-like tube: ~1.6 m meandering with several acute bends and a landmark
// set (mobile and anchored segments)
geometry::ColonModel BentTube();

// the camera pose at arc `arc_mm` on the centreline looking along it
geometry::Pose PoseAtArc(const geometry::ColonModel& m, double arc_mm);

// signed distance-like test: is `p` inside the closed deformed surface
// (ray parity over all triangles, majority of three directions)
bool InsideSurface(const geometry::Mesh& mesh, const std::vector<Eigen::Vector3f>& vertices,
                   const Eigen::Vector3d& p);

}  // namespace colonsim::physics::testing

#endif  // COLONSIM_TESTS_PHYSICS_TUBE_MODEL_H_
