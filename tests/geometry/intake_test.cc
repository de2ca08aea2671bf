// Mesh intake on small inline tubes: welding, dropping bad triangles,
// orientation, hole filling, refusal, simplification.
#include "colonsim/geometry/intake.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "colonsim/common/error.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace {

constexpr double kLengthMm = 200;

// a closed tube along z: `rings` rings of `sides` vertices, radius r, fan caps;
// outward normals
Mesh Tube(int rings = 21, int sides = 16, double r = 20) {
  Mesh m;
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < sides; ++j) {
      const double a = 2 * M_PI * j / sides;
      m.vertices_mm.emplace_back(r * std::cos(a), r * std::sin(a), kLengthMm * i / (rings - 1));
    }
  auto id = [sides](int i, int j) { return i * sides + (j % sides); };
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < sides; ++j) {
      m.triangles.emplace_back(id(i, j), id(i, j + 1), id(i + 1, j + 1));
      m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i + 1, j));
    }
  const int bottom = static_cast<int>(m.vertices_mm.size());
  m.vertices_mm.emplace_back(0, 0, 0);
  const int top = bottom + 1;
  m.vertices_mm.emplace_back(0, 0, kLengthMm);
  for (int j = 0; j < sides; ++j) {
    m.triangles.emplace_back(bottom, id(0, j + 1), id(0, j));
    m.triangles.emplace_back(top, id(rings - 1, j), id(rings - 1, j + 1));
  }
  return m;
}

double SignedVolume(const Mesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.vertices_mm[t[0]].cast<double>().dot(
             m.vertices_mm[t[1]].cast<double>().cross(m.vertices_mm[t[2]].cast<double>())) / 6.0;
  return v;
}

// every triangle with its own three vertices, as an STL file gives them
Mesh Soup(const Mesh& m) {
  Mesh s;
  for (const auto& t : m.triangles) {
    const int base = static_cast<int>(s.vertices_mm.size());
    for (int k = 0; k < 3; ++k) s.vertices_mm.push_back(m.vertices_mm[t[k]]);
    s.triangles.emplace_back(base, base + 1, base + 2);
  }
  return s;
}

IntakeConfig Config() { return IntakeConfig(); }

TEST(Intake, WeldsASoupIntoTheClosedTube) {
  const Mesh tube = Tube();
  Mesh m = Soup(tube);
  ASSERT_FALSE(IsClosed(m));
  const IntakeReport r = RepairMesh(m, kLengthMm, Config(), "soup.stl");
  EXPECT_EQ(r.input_vertices, static_cast<int>(3 * tube.triangles.size()));
  EXPECT_EQ(r.welded_vertices, r.input_vertices - static_cast<int>(tube.vertices_mm.size()));
  EXPECT_EQ(r.vertices, static_cast<int>(tube.vertices_mm.size()));
  EXPECT_EQ(r.triangles, static_cast<int>(tube.triangles.size()));
  EXPECT_EQ(r.holes_filled, 0);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(IsClosed(m));
  EXPECT_NEAR(SignedVolume(m), SignedVolume(tube), 1e-3 * SignedVolume(tube));
}

TEST(Intake, AGoodMeshIsKeptAsItIs) {
  const Mesh tube = Tube();
  Mesh m = tube;
  const IntakeReport r = RepairMesh(m, kLengthMm, Config(), "tube.ply");
  EXPECT_EQ(m.vertices_mm, tube.vertices_mm);
  EXPECT_EQ(m.triangles, tube.triangles);
  EXPECT_EQ(r.welded_vertices + r.reoriented + r.holes_filled + r.simplified_from, 0);
}

TEST(Intake, DropsDegenerateDuplicateAndNonManifoldTriangles) {
  Mesh m = Tube();
  const int n = static_cast<int>(m.triangles.size());
  m.triangles.emplace_back(0, 0, 1);                    // a repeated vertex
  m.triangles.push_back(m.triangles[5]);                // the same triangle again
  m.triangles.emplace_back(m.triangles[7][1], m.triangles[7][0], m.triangles[7][2]);  // again, turned
  // a fin: a third triangle on the edge of triangle 40, to a new vertex
  m.vertices_mm.emplace_back(0, 0, 100);
  const int tip = static_cast<int>(m.vertices_mm.size()) - 1;
  m.triangles.emplace_back(m.triangles[40][0], m.triangles[40][1], tip);
  const IntakeReport r = RepairMesh(m, kLengthMm, Config(), "bad.ply");
  EXPECT_EQ(r.degenerate_dropped, 1);
  EXPECT_EQ(r.duplicate_dropped, 2);
  EXPECT_EQ(r.non_manifold_dropped, 3);  // triangle 40, its neighbour on that edge, the fin
  EXPECT_GE(r.holes_filled, 1);          // the two wall triangles' gap, filled again
  EXPECT_TRUE(r.closed);
  EXPECT_GE(r.triangles, n - 2);
  EXPECT_GT(SignedVolume(m), 0);
}

TEST(Intake, TurnsInconsistentTrianglesAndPointsNormalsOut) {
  Mesh m = Tube();
  const double volume = SignedVolume(m);
  // every triangle turned (inward normals), then every third back
  for (size_t t = 0; t < m.triangles.size(); ++t)
    if (t % 3 != 0) std::swap(m.triangles[t][0], m.triangles[t][1]);
  const IntakeReport r = RepairMesh(m, kLengthMm, Config(), "turned.obj");
  EXPECT_GT(r.reoriented, 0);
  EXPECT_TRUE(r.closed);
  EXPECT_NEAR(SignedVolume(m), volume, 1e-6 * volume);
}

TEST(Intake, FillsASeamGapInTheWall) {
  Mesh m = Tube();
  // cut out two neighbouring quads in the middle ring: a gap ~ 16 x 10 mm
  const int ring = 10, sides = 16;
  std::erase_if(m.triangles, [&](const Eigen::Vector3i& t) {
    const int lo = t.minCoeff();
    return lo / sides == ring && (lo % sides == 3 || lo % sides == 4) && t.maxCoeff() < (ring + 2) * sides;
  });
  ASSERT_FALSE(IsClosed(m));
  const IntakeReport r = RepairMesh(m, kLengthMm, Config(), "gap.ply");
  EXPECT_EQ(r.holes_filled, 1);
  EXPECT_GT(r.largest_hole_mm, 10);
  EXPECT_LT(r.largest_hole_mm, 30);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(IsClosed(m));
  // the patch lies on the wall, not across the lumen
  EXPECT_NEAR(SignedVolume(m), SignedVolume(Tube()), 0.02 * SignedVolume(Tube()));
}

TEST(Intake, RefusesATubeCutInTwoNamingTheFileAndTheHole) {
  Mesh m = Tube();
  const int ring = 10, sides = 16;
  std::erase_if(m.triangles, [&](const Eigen::Vector3i& t) {
    return t.minCoeff() / sides == ring && t.maxCoeff() < (ring + 2) * sides;
  });
  IntakeConfig c = Config();
  c.max_hole_diameter_mm = 30;  // the cut is 40 mm across
  try {
    RepairMesh(m, kLengthMm, c, "cut.ply");
    FAIL() << "a 40 mm cut was filled";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cut.ply"), std::string::npos) << what;
    EXPECT_NE(what.find("hole"), std::string::npos) << what;
    EXPECT_NE(what.find("max_hole_diameter_mm"), std::string::npos) << what;
  }
}

TEST(Intake, RefusesWhatHasNoSurface) {
  Mesh m;
  m.vertices_mm = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}, {0, 0, 1}};
  EXPECT_THROW(RepairMesh(m, kLengthMm, Config(), "line.ply"), Error);
}

TEST(Intake, KeepsTheLargestPiece) {
  Mesh m = Tube();
  const Mesh far = Tube(3, 6, 2);
  const int base = static_cast<int>(m.vertices_mm.size());
  for (const auto& v : far.vertices_mm) m.vertices_mm.push_back(v + Eigen::Vector3f(100, 0, 0));
  for (const auto& t : far.triangles) m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  const IntakeReport r = RepairMesh(m, kLengthMm, Config(), "two.ply");
  EXPECT_EQ(r.components_dropped, 1);
  EXPECT_EQ(r.component_triangles_dropped, static_cast<int>(far.triangles.size()));
  EXPECT_EQ(r.triangles, static_cast<int>(Tube().triangles.size()));
}

TEST(Intake, SimplifiesADenseMeshToTheDensityAsked) {
  Mesh m = Tube(101, 64, 20);  // 12.9k triangles on 200 mm: 64 per mm
  IntakeConfig c = Config();
  c.max_triangles_per_mm = 20;
  const IntakeReport r = RepairMesh(m, kLengthMm, c, "dense.ply");
  EXPECT_EQ(r.simplified_from, 2 * 100 * 64 + 2 * 64);
  EXPECT_LE(r.triangles, 20 * kLengthMm * 1.05);
  EXPECT_GE(r.triangles, 20 * kLengthMm * 0.8);
  EXPECT_TRUE(IsClosed(m));
  EXPECT_NEAR(SignedVolume(m), SignedVolume(Tube(101, 64, 20)), 0.03 * SignedVolume(Tube(101, 64, 20)));
}

}  // namespace
}  // namespace colonsim::geometry
