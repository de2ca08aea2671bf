#include "colonsim/geometry/colon.h"

#include <gtest/gtest.h>

namespace colonsim::geometry {
namespace {

// an L-shaped centreline: 100 mm along x, then 100 mm along y
Centerline LShape() { return Centerline({{0, 0, 0}, {100, 0, 0}, {100, 100, 0}}); }

TEST(CenterlineTest, ArcLengthAndPoints) {
  const Centerline c = LShape();
  EXPECT_DOUBLE_EQ(c.length_mm(), 200.0);
  EXPECT_TRUE(c.PointAt(50).isApprox(Eigen::Vector3d(50, 0, 0)));
  EXPECT_TRUE(c.PointAt(150).isApprox(Eigen::Vector3d(100, 50, 0)));
  EXPECT_TRUE(c.PointAt(-5).isApprox(Eigen::Vector3d(0, 0, 0)));  // clamped
  EXPECT_NEAR(c.TangentAt(20).x(), 1.0, 1e-9);
  EXPECT_NEAR(c.TangentAt(180).y(), 1.0, 1e-9);
}

TEST(CenterlineTest, ProjectFindsNearestPoint) {
  const Centerline c = LShape();
  const auto p = c.Project({40, 7, 0});
  EXPECT_NEAR(p.arc_mm, 40, 1e-9);
  EXPECT_NEAR(p.distance_mm, 7, 1e-9);
  const auto q = c.Project({110, 60, 3});
  EXPECT_NEAR(q.arc_mm, 160, 1e-9);
  EXPECT_EQ(q.segment, 1);
  const auto w = c.ProjectNear({110, 60, 3}, 1, 0);
  EXPECT_NEAR(w.arc_mm, 160, 1e-9);
}

TEST(ColonModelTest, FinalizeMeasuresRadiusOfATube) {
  // a straight tube of radius 20 mm around the x axis
  ColonModel m;
  m.centerline = Centerline({{0, 0, 0}, {200, 0, 0}});
  for (int r = 0; r <= 50; ++r)
    for (int k = 0; k < 16; ++k) {
      const double th = 2 * M_PI * k / 16;
      m.mesh.vertices_mm.emplace_back(4.0f * r, 20 * std::cos(th), 20 * std::sin(th));
    }
  FinalizeColon(m);
  ASSERT_EQ(m.vertex_radius_mm.size(), m.mesh.vertices_mm.size());
  EXPECT_NEAR(m.vertex_radius_mm[100], 20.0, 1e-4);
  EXPECT_NEAR(m.vertex_arc_mm[16 * 10], 40.0, 1e-4);
  EXPECT_NEAR(m.RestRadiusAt(100.0), 20.0, 1e-4);
}

}  // namespace
}  // namespace colonsim::geometry
