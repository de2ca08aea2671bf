// A colon model: its wall surface, its centreline (rectum first, caecum last)
// and its landmarks. Millimetres throughout. Plain data; the code that builds,
// loads and measures it is in generator.h, io.h and stats.h.
#ifndef COLONSIM_GEOMETRY_COLON_H_
#define COLONSIM_GEOMETRY_COLON_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace colonsim::geometry {

class SurfaceIndex;  // surface_index.h

// a triangle surface; outward normals (counter-clockwise seen from outside)
struct Mesh {
  std::vector<Eigen::Vector3f> vertices_mm;
  std::vector<Eigen::Vector3i> triangles;
};

// where the tip is and where it looks: the camera looks along the body's +z,
// image x is the body's +x (right), image y is the body's +y (down)
struct Pose {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  Eigen::Vector3d Forward() const { return orientation * Eigen::Vector3d::UnitZ(); }
  Eigen::Vector3d Right() const { return orientation * Eigen::Vector3d::UnitX(); }
  Eigen::Vector3d Down() const { return orientation * Eigen::Vector3d::UnitY(); }
};

// nearest point of the centreline to a query point
struct CenterlineProjection {
  double arc_mm = 0;       // arc length from the rectum end
  double distance_mm = 0;  // distance of the query point from the centreline
  int segment = 0;         // index i of the segment points[i] -> points[i+1]
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d tangent = Eigen::Vector3d::UnitZ();  // unit, towards the caecum
};

// a polyline from the rectum to the caecum
class Centerline {
 public:
  Centerline() = default;
  explicit Centerline(std::vector<Eigen::Vector3d> points_mm);

  const std::vector<Eigen::Vector3d>& points_mm() const { return points_; }
  double length_mm() const { return arc_.empty() ? 0.0 : arc_.back(); }
  // arc length at point i
  double arc_mm(int i) const { return arc_[i]; }
  // point and unit tangent at arc length s (clamped to [0, length])
  Eigen::Vector3d PointAt(double arc_mm) const;
  Eigen::Vector3d TangentAt(double arc_mm) const;
  // nearest point; exhaustive over segments (about 1k), so cache where hot,
  // or pass a hint segment to search only a window around it
  CenterlineProjection Project(const Eigen::Vector3d& p_mm) const;
  CenterlineProjection ProjectNear(const Eigen::Vector3d& p_mm, int hint_segment,
                                   int window) const;

 private:
  int SegmentAt(double arc_mm) const;
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> arc_;
};

struct Landmark {
  std::string name;  // rectum, sigmoid, descending, splenic_flexure, transverse,
                     // hepatic_flexure, ascending, caecum
  double arc_mm = 0;  // where it starts along the centreline
};

struct ColonModel {
  std::string name;         // C0..C3, or the file stem
  std::string source_path;  // the mesh file, for messages ("" if generated)
  Mesh mesh;
  Centerline centerline;
  std::vector<Landmark> landmarks;  // may be empty for user meshes
  // filled by FinalizeColon:
  // per vertex, arc length of its nearest centreline point and its distance
  // to it (the local wall radius at rest)
  std::vector<float> vertex_arc_mm;
  std::vector<float> vertex_radius_mm;
  // the rest wall radius along the centreline, every kProfileStepMm: a low
  // percentile of the radii of the vertices near each arc length, i.e. the
  // free lumen there (folds count as narrowings)
  static constexpr double kProfileStepMm = 2.0;
  std::vector<float> radius_profile_mm;
  // inside tests against the wall (rest or deformed), shared by every world
  std::shared_ptr<const SurfaceIndex> surface_index;

  // O(1) lookup of the rest radius profile (linear interpolation, clamped)
  double RestRadiusAt(double arc_mm) const;
};

// fills the per-vertex fields, the radius profile and the surface index; call
// after building, loading or changing a model's mesh (LoadColon and
// GenerateColon do)
void FinalizeColon(ColonModel& model);

}  // namespace colonsim::geometry

#endif  // COLONSIM_GEOMETRY_COLON_H_
