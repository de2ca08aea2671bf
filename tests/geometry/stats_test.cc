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

// a unit cube's 12 triangles, faces outward, shifted by `o`
void AddCube(Mesh* m, const Eigen::Vector3f& o) {
  const int base = static_cast<int>(m->vertices_mm.size());
  for (int i = 0; i < 8; ++i) m->vertices_mm.push_back(o + Eigen::Vector3f(i & 1, (i >> 1) & 1, (i >> 2) & 1));
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m->triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    m->triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
  }
}

TEST(StatsTest, WindingNumberCountsHowOftenAPointIsEnclosed) {
  Mesh m;
  AddCube(&m, {0, 0, 0});
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, {0.5, 0.5, 0.5}), 1.0, 1e-9);
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, {0.9, 0.1, 0.7}), 1.0, 1e-9);
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, {1.5, 0.5, 0.5}), 0.0, 1e-9);
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, {-3, 7, 2}), 0.0, 1e-9);
  // a wall folded through another part of itself: two overlapping closed
  // sheets enclose their overlap twice; parity calls it outside
  AddCube(&m, {0.5f, 0.25f, 0.25f});
  const Eigen::Vector3d overlap(0.75, 0.5, 0.5);
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, overlap), 2.0, 1e-9);
  EXPECT_FALSE(InsideSurface(m, m.vertices_mm, overlap));
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, {0.2, 0.5, 0.5}), 1.0, 1e-9);
  // faces turned inward flip the sign
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(WindingNumber(m, m.vertices_mm, {0.2, 0.5, 0.5}), -1.0, 1e-9);
}

}  // namespace
}  // namespace colonsim::geometry
