// The surface index's inside test against the brute-force one (stats.h), at
// rest and on a deformed copy.
#include "colonsim/geometry/surface_index.h"

#include <gtest/gtest.h>

#include <random>

#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace {

TEST(SurfaceIndex, AgreesWithBruteForceParityOnAGeneratedColon) {
  const ColonModel m = GenerateColon(NamedColonParams(1), "C1");
  ASSERT_TRUE(m.surface_index);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> s(0, m.centerline.length_mm());
  int inside = 0, outside = 0;
  for (int k = 0; k < 400; ++k) {
    // points near the wall: on the centreline, moved sideways by 0-2 radii
    const double arc = s(rng);
    const Eigen::Vector3d p =
        m.centerline.PointAt(arc) + m.RestRadiusAt(arc) * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const bool brute = InsideSurface(m.mesh, m.mesh.vertices_mm, p);
    EXPECT_EQ(m.surface_index->Inside(p, m.mesh.vertices_mm), brute) << k << ": " << p.transpose();
    (brute ? inside : outside)++;
  }
  EXPECT_GT(inside, 50);
  EXPECT_GT(outside, 50);
}

TEST(SurfaceIndex, FollowsMovedVerticesWithinTheirCells) {
  ColonModel m = GenerateColon(NamedColonParams(0), "C0");
  const SurfaceIndex index(m.mesh, 4.0);
  // the point just inside the wall at one vertex; then that vertex and its
  // neighbours pulled inwards past it (less than a cell)
  const int v = 1234;
  const Eigen::Vector3d c = m.centerline.PointAt(m.vertex_arc_mm[v]);
  const Eigen::Vector3d out = (m.mesh.vertices_mm[v].cast<double>() - c).normalized();
  const Eigen::Vector3d p = m.mesh.vertices_mm[v].cast<double>() - 1.0 * out;
  ASSERT_TRUE(index.Inside(p, m.mesh.vertices_mm));
  std::vector<Eigen::Vector3f> moved = m.mesh.vertices_mm;
  for (size_t i = 0; i < moved.size(); ++i)
    if ((moved[i].cast<double>() - p).norm() < 8.0) moved[i] -= (2.0 * out).cast<float>();
  EXPECT_FALSE(index.Inside(p, moved));
  EXPECT_EQ(index.Inside(p, moved), InsideSurface(m.mesh, moved, p));
}

}  // namespace
}  // namespace colonsim::geometry
