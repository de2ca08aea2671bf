#include "tube_model.h"

#include "colonsim/geometry/stats.h"

#include <Eigen/Geometry>
#include <cmath>

namespace colonsim::physics::testing {

geometry::ColonModel Tube(const std::vector<Eigen::Vector3d>& path_mm, double radius_mm,
                          double ring_step_mm, int ring_vertices) {
  geometry::ColonModel m;
  m.name = "tube";
  // resample the path every 1 mm for the centreline
  geometry::Centerline coarse(path_mm);
  std::vector<Eigen::Vector3d> fine;
  const int steps = static_cast<int>(std::ceil(coarse.length_mm()));
  for (int i = 0; i <= steps; ++i) fine.push_back(coarse.PointAt(coarse.length_mm() * i / steps));
  m.centerline = geometry::Centerline(fine);
  const double len = m.centerline.length_mm();
  const int rings = static_cast<int>(std::round(len / ring_step_mm));
  // rotation-minimising frames so rings do not twist at bends
  Eigen::Vector3d t0 = m.centerline.TangentAt(0);
  Eigen::Vector3d nrm = t0.unitOrthogonal();
  auto& v = m.mesh.vertices_mm;
  auto& tris = m.mesh.triangles;
  for (int r = 0; r <= rings; ++r) {
    const double s = len * r / rings;
    const Eigen::Vector3d c = m.centerline.PointAt(s);
    const Eigen::Vector3d t = m.centerline.TangentAt(s);
    nrm = (nrm - nrm.dot(t) * t).normalized();
    const Eigen::Vector3d bin = t.cross(nrm);
    for (int k = 0; k < ring_vertices; ++k) {
      const double th = 2 * M_PI * k / ring_vertices;
      v.push_back((c + radius_mm * (std::cos(th) * nrm + std::sin(th) * bin)).cast<float>());
    }
  }
  auto id = [&](int r, int k) { return r * ring_vertices + (k % ring_vertices); };
  for (int r = 0; r < rings; ++r)
    for (int k = 0; k < ring_vertices; ++k) {
      // outward normals: (k -> k+1) turns positively about the tangent
      tris.emplace_back(id(r, k), id(r, k + 1), id(r + 1, k + 1));
      tris.emplace_back(id(r, k), id(r + 1, k + 1), id(r + 1, k));
    }
  const int c0 = static_cast<int>(v.size());
  v.push_back(m.centerline.PointAt(0).cast<float>());
  const int c1 = static_cast<int>(v.size());
  v.push_back(m.centerline.PointAt(len).cast<float>());
  for (int k = 0; k < ring_vertices; ++k) {
    tris.emplace_back(c0, id(0, k + 1), id(0, k));
    tris.emplace_back(c1, id(rings, k), id(rings, k + 1));
  }
  geometry::FinalizeColon(m);
  return m;
}

geometry::ColonModel StraightTube(double length_mm, double radius_mm) {
  return Tube({{0, 0, 0}, {length_mm, 0, 0}}, radius_mm);
}

geometry::ColonModel BentTube() {
  // a meander with acute bends (corners rounded by the fine resampling only)
  std::vector<Eigen::Vector3d> p = {{0, 0, 0},     {200, 0, 0},    {260, 60, 0},
                                    {200, 120, 0}, {60, 140, 0},   {40, 220, 0},
                                    {160, 300, 40}, {320, 300, 40}, {380, 240, 20},
                                    {330, 170, 0}, {450, 120, 0},  {500, 250, 0}};
  // round the corners so the tube does not fold into itself
  std::vector<Eigen::Vector3d> smooth;
  for (size_t i = 0; i < p.size(); ++i) {
    if (i == 0 || i + 1 == p.size()) {
      smooth.push_back(p[i]);
      continue;
    }
    const Eigen::Vector3d a = p[i] + 0.3 * (p[i - 1] - p[i]);
    const Eigen::Vector3d b = p[i] + 0.3 * (p[i + 1] - p[i]);
    for (int k = 0; k <= 8; ++k) {  // quadratic Bezier a -> p[i] -> b
      const double t = k / 8.0;
      smooth.push_back((1 - t) * (1 - t) * a + 2 * (1 - t) * t * p[i] + t * t * b);
    }
  }
  geometry::ColonModel m = Tube(smooth, 22.0);
  const double L = m.centerline.length_mm();
  const char* names[] = {"rectum",     "sigmoid",         "descending", "splenic_flexure",
                         "transverse", "hepatic_flexure", "ascending",  "caecum"};
  const double at[] = {0, 0.12, 0.3, 0.45, 0.5, 0.75, 0.8, 0.93};
  for (int i = 0; i < 8; ++i) m.landmarks.push_back({names[i], at[i] * L});
  return m;
}

geometry::Pose PoseAtArc(const geometry::ColonModel& m, double arc_mm) {
  geometry::Pose p;
  p.position_mm = m.centerline.PointAt(arc_mm);
  p.orientation =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), m.centerline.TangentAt(arc_mm));
  return p;
}

bool InsideSurface(const geometry::Mesh& mesh, const std::vector<Eigen::Vector3f>& vertices,
                   const Eigen::Vector3d& p) {
  return geometry::InsideSurface(mesh, vertices, p);
}

}  // namespace colonsim::physics::testing
