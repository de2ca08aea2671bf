#include "colonsim/geometry/insufflate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <tuple>
#include <vector>

#include "colonsim/common/error.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace {

using Vec3 = Eigen::Vector3d;

// A closed tube around a centreline in the xy-plane: a ring of
// `ring_vertices` every ~`step_mm` of arc at radius(arc, angle), both ends
// capped by a fan; outward winding. Vertex i * ring_vertices + k is ring i,
// angle 2 pi k / ring_vertices (angle 0 along +z).
ColonModel Tube(const std::vector<Vec3>& points, const std::function<double(double, double)>& radius,
                double step_mm = 3, int ring_vertices = 24) {
  ColonModel m;
  m.name = "tube";
  m.centerline = Centerline(points);
  const double length = m.centerline.length_mm();
  const int rings = static_cast<int>(std::round(length / step_mm)) + 1;
  const Vec3 e1 = Vec3::UnitZ();
  for (int i = 0; i < rings; ++i) {
    const double s = length * i / (rings - 1);
    const Vec3 c = m.centerline.PointAt(s), e2 = m.centerline.TangentAt(s).cross(e1);
    for (int k = 0; k < ring_vertices; ++k) {
      const double a = 2 * M_PI * k / ring_vertices;
      m.mesh.vertices_mm.push_back((c + radius(s, a) * (std::cos(a) * e1 + std::sin(a) * e2)).cast<float>());
    }
  }
  const int start = rings * ring_vertices, end = start + 1;
  m.mesh.vertices_mm.push_back(m.centerline.PointAt(0).cast<float>());
  m.mesh.vertices_mm.push_back(m.centerline.PointAt(length).cast<float>());
  auto at = [&](int i, int k) { return i * ring_vertices + (k % ring_vertices); };
  for (int i = 0; i + 1 < rings; ++i)
    for (int k = 0; k < ring_vertices; ++k) {
      m.mesh.triangles.emplace_back(at(i, k), at(i, k + 1), at(i + 1, k));
      m.mesh.triangles.emplace_back(at(i, k + 1), at(i + 1, k + 1), at(i + 1, k));
    }
  for (int k = 0; k < ring_vertices; ++k) {
    m.mesh.triangles.emplace_back(start, at(0, k + 1), at(0, k));
    m.mesh.triangles.emplace_back(end, at(rings - 1, k), at(rings - 1, k + 1));
  }
  FinalizeColon(m);
  return m;
}

std::vector<Vec3> Straight(double length_mm) { return {{0, 0, 0}, {length_mm, 0, 0}}; }

// two parallel limbs along x, `apart_mm` between their centrelines, joined by
// a half circle: out along y = 0, back along y = apart_mm
std::vector<Vec3> Hairpin(double limb_mm, double apart_mm) {
  std::vector<Vec3> p;
  for (int i = 0; i <= 20; ++i) p.emplace_back(limb_mm * i / 20, 0, 0);
  const double r = apart_mm / 2;
  for (int i = 1; i < 40; ++i) {
    const double a = M_PI * i / 40;
    p.emplace_back(limb_mm + r * std::sin(a), r - r * std::cos(a), 0);
  }
  for (int i = 0; i <= 20; ++i) p.emplace_back(limb_mm * (20 - i) / 20, apart_mm, 0);
  return p;
}

// distance of a vertex from the x axis
double AxisDistance(const ColonModel& m, int v) { return m.mesh.vertices_mm[v].tail<2>().norm(); }

Vec3 ClosestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // minimise over the barycentric triangle: the interior foot if inside,
  // else the nearest point on an edge
  const Vec3 n = (b - a).cross(c - a);
  const Vec3 q = p - (p - a).dot(n) / n.squaredNorm() * n;
  const double u = (c - b).cross(q - b).dot(n), v = (a - c).cross(q - c).dot(n), w = (b - a).cross(q - a).dot(n);
  if (u >= 0 && v >= 0 && w >= 0) return q;
  auto on_edge = [&](const Vec3& x, const Vec3& y) {
    const double t = std::clamp((p - x).dot(y - x) / (y - x).squaredNorm(), 0.0, 1.0);
    return Vec3(x + t * (y - x));
  };
  Vec3 best = on_edge(a, b);
  for (const Vec3& e : {on_edge(b, c), on_edge(c, a)})
    if ((e - p).norm() < (best - p).norm()) best = e;
  return best;
}

// pairs of triangles that share no vertex and cross (an edge of one passes
// through the other), found over a hash grid of their boxes
int SelfIntersections(const Mesh& mesh) {
  const double cell = 6;
  std::map<std::tuple<int, int, int>, std::vector<int>> grid;
  auto corner = [&](int t, int k) { return Vec3(mesh.vertices_mm[mesh.triangles[t][k]].cast<double>()); };
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    Eigen::AlignedBox3d box;
    for (int k = 0; k < 3; ++k) box.extend(corner(t, k));
    const Eigen::Vector3i lo = (box.min() / cell).array().floor().cast<int>();
    const Eigen::Vector3i hi = (box.max() / cell).array().floor().cast<int>();
    for (int i = lo[0]; i <= hi[0]; ++i)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (int k = lo[2]; k <= hi[2]; ++k) grid[{i, j, k}].push_back(t);
  }
  auto crosses = [&](const Vec3& p, const Vec3& q, int t) {
    const Vec3 a = corner(t, 0), e1 = corner(t, 1) - a, e2 = corner(t, 2) - a, d = q - p;
    const Vec3 h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-12) return false;
    const Vec3 s = p - a;
    const double u = s.dot(h) / det;
    const Vec3 g = s.cross(e1);
    const double v = d.dot(g) / det, x = e2.dot(g) / det;
    return u >= 0 && v >= 0 && u + v <= 1 && x >= 0 && x <= 1;
  };
  std::set<std::pair<int, int>> hits;
  for (const auto& [key, list] : grid)
    for (size_t a = 0; a < list.size(); ++a)
      for (size_t b = a + 1; b < list.size(); ++b) {
        const auto &ta = mesh.triangles[list[a]], &tb = mesh.triangles[list[b]];
        bool shared = false;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) shared |= ta[i] == tb[j];
        if (shared) continue;
        bool hit = false;
        for (int e = 0; e < 3 && !hit; ++e)
          hit = crosses(corner(list[a], e), corner(list[a], (e + 1) % 3), list[b]) ||
                crosses(corner(list[b], e), corner(list[b], (e + 1) % 3), list[a]);
        if (hit) hits.insert({std::min(list[a], list[b]), std::max(list[a], list[b])});
      }
  return static_cast<int>(hits.size());
}

TEST(InsufflationTest, ThinTubeInflatesTowardsTheTarget) {
  ColonModel m = Tube(Straight(300), [](double, double) { return 8.0; });
  const InsufflationConfig cfg;
  const InsufflationReport r = Insufflate(m, cfg);
  ASSERT_TRUE(r.applied);
  EXPECT_NEAR(r.before.median_mm, 8.0, 0.1);
  // the target, as far as the largest scale allows
  const double reached = std::min(cfg.target_radius_mm, cfg.max_factor * 8);
  EXPECT_NEAR(r.after.median_mm, reached, 0.5);
  EXPECT_GT(r.after.p10_mm, reached - 2);
  // the middle ring is round at that radius, the end caps stay put
  for (int k = 0; k < 24; ++k) EXPECT_NEAR(AxisDistance(m, 50 * 24 + k), reached, 0.1);
  EXPECT_NEAR(m.mesh.vertices_mm[101 * 24].x(), 0.0, 1e-4);
  EXPECT_NEAR(m.mesh.vertices_mm[101 * 24 + 1].x(), 300.0, 1e-4);
  EXPECT_NEAR(r.max_growth_mm, reached - 8, 0.5);
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_EQ(r.loop_gap_violations, 0);
  EXPECT_EQ(r.new_crossings, 0);
  EXPECT_EQ(r.clearance_limited_vertices, 0);
  // the model was finalized again
  EXPECT_NEAR(m.RestRadiusAt(150), reached, 0.5);
  EXPECT_TRUE(IsClosed(m.mesh));
  EXPECT_EQ(SelfIntersections(m.mesh), 0);

  // a larger scale reaches the target
  ColonModel wider = Tube(Straight(300), [](double, double) { return 8.0; });
  InsufflationConfig more = cfg;
  more.max_factor = 4;
  EXPECT_NEAR(Insufflate(wider, more).after.median_mm, cfg.target_radius_mm, 0.5);
}

TEST(InsufflationTest, TubeKeepsTheRelativeDepthOfAFold) {
  // a ring-shaped fold at 150 mm narrowing the lumen to 70% (base radius 10
  // mm, so that the largest scale does not cap the factor anywhere)
  auto radius = [](double s, double) { return 10.0 * (1 - 0.3 * std::exp(-std::pow((s - 150) / 4, 2))); };
  ColonModel m = Tube(Straight(300), radius);
  const InsufflationReport r = Insufflate(m, {});
  ASSERT_TRUE(r.applied);
  // rings 50 (the fold, s = 150) and 43 (s = 129, outside it)
  auto mean_ring = [&](int ring) {
    double sum = 0;
    for (int k = 0; k < 24; ++k) sum += AxisDistance(m, ring * 24 + k);
    return sum / 24;
  };
  EXPECT_NEAR(radius(150, 0) / radius(129, 0), 0.70, 0.005);
  EXPECT_NEAR(mean_ring(50) / mean_ring(43), 0.70, 0.03);
  EXPECT_GT(mean_ring(43), 20.0);  // and it did inflate
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_EQ(SelfIntersections(m.mesh), 0);
}

TEST(InsufflationTest, AnInflatedColonIsLeftBitwise) {
  ColonModel m = Tube(Straight(300), [](double s, double) { return 19.0 + std::sin(s / 10); });
  const ColonModel before = m;
  const InsufflationConfig cfg;
  ASSERT_GE(MeasureRadii(m).median_mm, cfg.inflated_median_mm);
  const InsufflationReport r = Insufflate(m, cfg);
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(m.mesh.vertices_mm, before.mesh.vertices_mm);
  EXPECT_EQ(m.vertex_radius_mm, before.vertex_radius_mm);
  EXPECT_EQ(m.radius_profile_mm, before.radius_profile_mm);
  EXPECT_EQ(r.after.median_mm, r.before.median_mm);

  // and so is a collapsed one with insufflation disabled
  ColonModel thin = Tube(Straight(300), [](double, double) { return 8.0; });
  const auto thin_before = thin.mesh.vertices_mm;
  InsufflationConfig off;
  off.enabled = false;
  EXPECT_FALSE(Insufflate(thin, off).applied);
  EXPECT_EQ(thin.mesh.vertices_mm, thin_before);
}

TEST(InsufflationTest, HairpinLimbsKeepTheGapBetweenThem) {
  // two limbs of radius 8 mm whose walls face each other 10 mm apart
  const double limb = 200, apart = 26, r0 = 8;
  ColonModel m = Tube(Hairpin(limb, apart), [&](double, double) { return r0; });
  const Mesh rest = m.mesh;
  const InsufflationConfig cfg;
  const InsufflationReport r = Insufflate(m, cfg);
  ASSERT_TRUE(r.applied);
  EXPECT_GT(r.clearance_limited_vertices, 0);
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_EQ(r.loop_gap_violations, 0);
  EXPECT_EQ(r.new_crossings, 0);
  EXPECT_GT(r.after.median_mm, 15.0);  // the sides away from the other limb inflated
  // the nearest approach of a vertex of one limb's straight part (y < 13) to
  // a triangle of the other limb's, measured here by brute force
  auto vertex = [&](int v) { return Vec3(m.mesh.vertices_mm[v].cast<double>()); };
  double nearest = INFINITY, nearest_rest = INFINITY;
  for (int v = 0; v < static_cast<int>(m.mesh.vertices_mm.size()); ++v) {
    if (rest.vertices_mm[v].y() > apart / 2 || rest.vertices_mm[v].x() > limb) continue;
    for (const auto& t : m.mesh.triangles) {
      const Vec3 a = vertex(t[0]), b = vertex(t[1]), c = vertex(t[2]);
      if (rest.vertices_mm[t[0]].y() < apart / 2 || rest.vertices_mm[t[0]].x() > limb) continue;
      if ((a - vertex(v)).norm() > 30) continue;
      nearest = std::min(nearest, (ClosestOnTriangle(vertex(v), a, b, c) - vertex(v)).norm());
      const Vec3 ra = rest.vertices_mm[t[0]].cast<double>(), rb = rest.vertices_mm[t[1]].cast<double>(),
                 rc = rest.vertices_mm[t[2]].cast<double>(), rv = rest.vertices_mm[v].cast<double>();
      nearest_rest = std::min(nearest_rest, (ClosestOnTriangle(rv, ra, rb, rc) - rv).norm());
    }
  }
  EXPECT_NEAR(nearest_rest, apart - 2 * r0, 0.1);
  EXPECT_GE(nearest, cfg.min_gap_mm - 0.01);
  EXPECT_LT(nearest, apart - 2 * r0);  // the inner walls did come closer
  EXPECT_GE(r.min_loop_gap_after_mm, cfg.min_gap_mm - 0.01);
  EXPECT_LE(r.min_loop_gap_after_mm, nearest + 0.01);
  EXPECT_EQ(SelfIntersections(m.mesh), 0);
}

TEST(InsufflationTest, RefusesAnUnfinalizedModelAndBadValues) {
  ColonModel m = Tube(Straight(300), [](double, double) { return 8.0; });
  InsufflationConfig bad;
  bad.max_factor = 0.5;
  EXPECT_THROW(Insufflate(m, bad), Error);
  bad = {};
  bad.facing_min_cos = 0;
  EXPECT_THROW(Insufflate(m, bad), Error);
  m.vertex_arc_mm.clear();
  EXPECT_THROW(Insufflate(m, {}), Error);
}

TEST(InsufflationTest, RealCollapsedColonBecomesNavigable) {
  const std::string path = std::string(COLONSIM_ROOT) + "/../shared/data/ct00090.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  LoadOptions as_segmented;  // LoadColon would insufflate it itself
  as_segmented.insufflation.enabled = false;
  ColonModel m = LoadColon(path, "", as_segmented);
  const InsufflationConfig cfg;
  const InsufflationReport r = Insufflate(m, cfg);
  ASSERT_TRUE(r.applied);
  // measured: before 7.3 / 12.7 / 22.2, after 12.8 / 20.9 / 30.6 mm
  EXPECT_NEAR(r.before.p10_mm, 7.3, 0.3);
  EXPECT_GT(r.after.p10_mm, 12.0);
  EXPECT_GT(r.after.median_mm, 19.5);
  EXPECT_LT(r.after.p90_mm, 35.0);
  EXPECT_EQ(r.flipped_triangles, 0);
  EXPECT_EQ(r.loop_gap_violations, 0);
  EXPECT_EQ(r.new_crossings, 0);
  // loops already closer than min_gap at rest (0.9 mm) come no closer
  EXPECT_GE(r.min_loop_gap_after_mm, r.min_loop_gap_before_mm - 0.01);
  EXPECT_TRUE(IsClosed(m.mesh));
  EXPECT_EQ(SelfIntersections(m.mesh), 0);
}

}  // namespace
}  // namespace colonsim::geometry
