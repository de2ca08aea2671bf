// A small test colon: a tube along a straight or circular centreline with
// optional haustral-like folds, built inline so the render and vision tests
// need no geometry module and no files.
#ifndef COLONSIM_TESTS_RENDER_TUBE_H_
#define COLONSIM_TESTS_RENDER_TUBE_H_

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "colonsim/geometry/colon.h"

namespace colonsim::testing {

struct Tube {
  geometry::Mesh mesh;
  std::vector<float> vertex_arc_mm;
  double bend_radius_mm = 0;  // 0 = straight along +z

  // centreline point and unit tangent at arc length s
  Eigen::Vector3d Point(double s) const {
    if (bend_radius_mm <= 0) return {0, 0, s};
    const double phi = s / bend_radius_mm;
    return {bend_radius_mm * (1 - std::cos(phi)), 0, bend_radius_mm * std::sin(phi)};
  }
  Eigen::Vector3d Tangent(double s) const {
    if (bend_radius_mm <= 0) return {0, 0, 1};
    const double phi = s / bend_radius_mm;
    return {std::sin(phi), 0, std::cos(phi)};
  }
};

// rings every `step_mm`, `sides` vertices per ring, CCW seen from outside;
// folds narrow the radius by `fold_depth` (fraction) every `fold_spacing_mm`
inline Tube MakeTube(double length_mm, double radius_mm, double bend_radius_mm = 0,
                     double fold_depth = 0.0, double fold_spacing_mm = 30.0,
                     double step_mm = 4.0, int sides = 24) {
  Tube tube;
  tube.bend_radius_mm = bend_radius_mm;
  const int rings = static_cast<int>(length_mm / step_mm) + 1;
  for (int i = 0; i < rings; ++i) {
    const double s = i * step_mm;
    const Eigen::Vector3d c = tube.Point(s), t = tube.Tangent(s);
    const Eigen::Vector3d b(0, 1, 0);
    const Eigen::Vector3d n = b.cross(t);  // n x b = t
    const double phase = std::fmod(s, fold_spacing_mm) / fold_spacing_mm - 0.5;
    const double r = radius_mm * (1.0 - fold_depth * std::exp(-phase * phase / 0.01));
    for (int j = 0; j < sides; ++j) {
      const double th = 2 * M_PI * j / sides;
      Eigen::Vector3d p = c + r * (std::cos(th) * n + std::sin(th) * b);
      tube.mesh.vertices_mm.push_back(p.cast<float>());
      tube.vertex_arc_mm.push_back(static_cast<float>(s));
    }
  }
  for (int i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      const int a = i * sides + j, b = i * sides + (j + 1) % sides;
      const int c = (i + 1) * sides + (j + 1) % sides, d = (i + 1) * sides + j;
      tube.mesh.triangles.emplace_back(a, b, c);
      tube.mesh.triangles.emplace_back(a, c, d);
    }
  }
  return tube;
}

}  // namespace colonsim::testing

#endif  // COLONSIM_TESTS_RENDER_TUBE_H_
