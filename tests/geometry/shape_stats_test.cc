#include "colonsim/geometry/shape_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace colonsim::geometry {
namespace {

Centerline Straight(double length_mm) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i <= static_cast<int>(length_mm); ++i) p.emplace_back(0, 0, i);
  return Centerline(p);
}

Centerline Semicircle(double radius_mm) {
  std::vector<Eigen::Vector3d> p;
  const int n = 2000;
  for (int i = 0; i <= n; ++i) {
    const double a = M_PI * i / n;
    p.emplace_back(radius_mm * std::cos(a), radius_mm * std::sin(a), 0);
  }
  return Centerline(p);
}

// y = amplitude sin(2 pi x / wavelength), sampled every 0.25 mm of x
Centerline Sine(double length_mm, double wavelength_mm, double amplitude_mm) {
  std::vector<Eigen::Vector3d> p;
  for (double x = 0; x <= length_mm; x += 0.25)
    p.emplace_back(x, amplitude_mm * std::sin(2 * M_PI * x / wavelength_mm), 0);
  return Centerline(p);
}

TEST(ShapeStatsTest, StraightTubeHasTortuosityOneAndNoCurvature) {
  ColonModel m;
  m.centerline = Straight(1200);
  const ShapeStats s = ComputeShapeStats(m);
  EXPECT_NEAR(s.length_mm, 1200, 1e-6);
  EXPECT_EQ(s.acute_bends, 0);
  EXPECT_NEAR(s.tortuosity, 1.0, 1e-9);
  EXPECT_FALSE(s.segments_from_landmarks);
  ASSERT_EQ(s.segments.size(), 4u);
  for (const auto& seg : s.segments) EXPECT_NEAR(seg.arc_mm, 300, 1e-6);
  EXPECT_LT(s.curvature_rms_total_per_m, 1e-6);
}

TEST(ShapeStatsTest, SemicircleIsHalfPiTortuousAsAWhole) {
  const double r = 200;
  const Centerline c = Semicircle(r);
  // one segment spanning the whole arc: landmarks at the very end
  const std::vector<Landmark> marks = {{"rectum", 0}, {"descending", 1}, {"splenic_flexure", 2},
                                       {"hepatic_flexure", 3}};
  bool from_landmarks = false;
  const auto segs = SegmentTortuosities(c, marks, &from_landmarks);
  EXPECT_TRUE(from_landmarks);
  ASSERT_EQ(segs.size(), 4u);
  EXPECT_EQ(segs.back().name, "ascending");
  // the last segment spans the arc from 3 mm on: angle a, arc r a, chord 2 r sin(a / 2)
  const double a = M_PI - 3.0 / r;
  EXPECT_NEAR(segs.back().tortuosity, (r * a) / (2 * r * std::sin(a / 2)), 1e-3);
  EXPECT_NEAR(segs.back().tortuosity, M_PI / 2, 0.01);
  // each quarter of a semicircle spans 45 deg: arc / chord = (pi / 4) / (2 sin(pi / 8))
  const auto quarters = SegmentTortuosities(c, {});
  for (const auto& q : quarters) EXPECT_NEAR(q.tortuosity, (M_PI / 4) / (2 * std::sin(M_PI / 8)), 1e-3);
}

TEST(ShapeStatsTest, SineCurvatureLandsInItsWavelengthBand) {
  const double wavelength = 150, amplitude = 4;
  const Centerline c = Sine(3000, wavelength, amplitude);
  const auto rms = CurvatureSpectrum(c, kCurvatureBandEdgesMm);
  ASSERT_EQ(rms.size(), 5u);
  // small amplitude: curvature ~ A k^2 sin(kx), rms A k^2 / sqrt 2
  const double k = 2 * M_PI / wavelength;
  const double expected_per_m = 1000 * amplitude * k * k / std::sqrt(2.0);
  EXPECT_NEAR(rms[2], expected_per_m, 0.05 * expected_per_m);  // the 100-250 mm band
  double others = 0;
  for (int b : {0, 1, 3, 4}) others += rms[b] * rms[b];
  EXPECT_LT(std::sqrt(others), 0.1 * rms[2]);
}

TEST(ShapeStatsTest, CircleArcCurvatureMatchesItsRadius) {
  // a semicircle of radius 200: curvature 5 rad/m; its tangent turns once
  // per 1257 mm, so the bending sits in the longest band
  const auto rms = CurvatureSpectrum(Semicircle(200), kCurvatureBandEdgesMm);
  double total = 0;
  for (double r : rms) total += r * r;
  EXPECT_GT(std::sqrt(total), 0.7 * 5.0);
  EXPECT_LT(std::sqrt(total), 1.2 * 5.0);
  EXPECT_GT(rms[4], rms[0] + rms[1] + rms[2]);
}

TEST(ShapeStatsTest, MaxTurningCountsTheTightestStretch) {
  // a straight line turns nowhere; a semicircle of radius 30 turns 180 deg
  // in its 94 mm, of which its 10 mm chords see 8 turns of 19.1 deg (153:
  // they round off a bend's last chord at either end); of radius 200 (628
  // mm of arc) a 150 mm window holds 150 / 200 rad = 43 deg
  EXPECT_NEAR(MaxTurning(Straight(600), 150), 0.0, 1e-6);
  EXPECT_NEAR(MaxTurning(Semicircle(30), 150), 8 * 2 * std::asin(5.0 / 30) * 180 / M_PI, 2.0);
  EXPECT_NEAR(MaxTurning(Semicircle(200), 150), 150.0 / 200.0 * 180.0 / M_PI, 2.0);
  // a straight run, then a tight S (two 90 deg turns of radius 20 in
  // opposite ways), then straight: the window finds the S, 180 deg in all
  // less what the chords round off
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 200; ++i) p.emplace_back(0, i, 0);
  for (int i = 0; i <= 100; ++i) {
    const double a = 0.5 * M_PI * i / 100;
    p.emplace_back(20 - 20 * std::cos(a), 200 + 20 * std::sin(a), 0);
  }
  for (int i = 1; i <= 100; ++i) {
    const double a = 0.5 * M_PI * i / 100;
    p.emplace_back(20 + 20 * std::sin(a), 220 + 20 - 20 * std::cos(a), 0);
  }
  for (int i = 1; i < 200; ++i) p.emplace_back(40, 240 + i, 0);
  EXPECT_GT(MaxTurning(Centerline(p), 150), 150.0);
  EXPECT_LT(MaxTurning(Centerline(p), 150), 185.0);
  // sub-millimetre jitter (0.3 mm, alternating) along a straight line adds
  // little turning against a sigmoid's 300-600 deg
  std::vector<Eigen::Vector3d> q;
  for (int i = 0; i <= 600; ++i) q.emplace_back(0.3 * ((i * 7919) % 3 - 1), 0, i);
  EXPECT_LT(MaxTurning(Centerline(q), 150), 70.0);
}

TEST(ShapeStatsTest, PercentilesAndRanks) {
  std::vector<double> v;
  for (int i = 100; i >= 0; --i) v.push_back(i);  // 0..100, unsorted
  const Distribution d = Summarise(v);
  EXPECT_EQ(d.n, 101);
  EXPECT_NEAR(d.p10, 10, 1e-9);
  EXPECT_NEAR(d.p50, 50, 1e-9);
  EXPECT_NEAR(d.p90, 90, 1e-9);
  EXPECT_NEAR(d.mean, 50, 1e-9);
  EXPECT_NEAR(PercentileRank(v, 50), 50.0, 1e-9);
  EXPECT_NEAR(PercentileRank(v, -1), 0.0, 1e-9);
  EXPECT_NEAR(PercentileRank(v, 1000), 100.0, 1e-9);
}

}  // namespace
}  // namespace colonsim::geometry
