#include "colonsim/geometry/stats.h"

#include <gtest/gtest.h>

namespace colonsim::geometry {
namespace {

// a polyline: straight, a circular turn of `turn_deg` at radius r, straight
Centerline Turn(double turn_deg, double r) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i <= 100; ++i) p.emplace_back(0, i - 100.0, 0);
  const double turn = turn_deg * M_PI / 180;
  const int n = static_cast<int>(r * turn);
  for (int i = 1; i <= n; ++i) {
    const double a = turn * i / n;
    p.emplace_back(r - r * std::cos(a), r * std::sin(a), 0);
  }
  const Eigen::Vector3d end = p.back(), dir(std::sin(turn), std::cos(turn), 0);
  for (int i = 1; i <= 100; ++i) p.push_back(end + i * dir);
  return Centerline(p);
}

TEST(StatsTest, AcuteBendCountsSharpTurnsOnly) {
  EXPECT_EQ(CountAcuteBends(Turn(150, 15)), 1);  // hairpin
  EXPECT_EQ(CountAcuteBends(Turn(150, 80)), 0);  // wide U: never 90 deg within 40 mm
  EXPECT_EQ(CountAcuteBends(Turn(60, 10)), 0);   // sharp but shallow
}

TEST(StatsTest, ClosedDetectsBoundaryEdges) {
  Mesh tetra;
  tetra.vertices_mm = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.triangles = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  EXPECT_TRUE(IsClosed(tetra));
  EXPECT_TRUE(InsideSurface(tetra, tetra.vertices_mm, {0.1, 0.1, 0.1}));
  EXPECT_FALSE(InsideSurface(tetra, tetra.vertices_mm, {0.6, 0.6, 0.6}));
  EXPECT_FALSE(InsideSurface(tetra, tetra.vertices_mm, {-0.1, 0.2, 0.2}));
  tetra.triangles.pop_back();
  EXPECT_FALSE(IsClosed(tetra));
}

}  // namespace
}  // namespace colonsim::geometry
