// The realistic family's path steps and lumen (src/geometry/generator_tube.cc).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "generator_internal.h"

namespace colonsim::geometry::internal {
namespace {

using Eigen::Vector3d;

double Length(const std::vector<Vector3d>& p) {
  double len = 0;
  for (size_t i = 1; i < p.size(); ++i) len += (p[i] - p[i - 1]).norm();
  return len;
}

// the closest approach of stations more than `exclusion_mm` apart along the path
double ClosestPass(const std::vector<Vector3d>& p, double exclusion_mm) {
  const std::vector<Vector3d> q = Resample(p, 1.0);
  double best = 1e9;
  const int skip = static_cast<int>(std::ceil(exclusion_mm));
  for (size_t i = 0; i < q.size(); ++i)
    for (size_t j = i + skip; j < q.size(); ++j) best = std::min(best, (q[i] - q[j]).norm());
  return best;
}

// a hairpin in the x-y plane: 300 mm out along x, a half circle of radius
// `bend_mm`, 300 mm back, its limbs 2 bend_mm apart centre to centre
std::vector<Vector3d> Hairpin(double bend_mm) {
  std::vector<Vector3d> p;
  for (double x = 0; x < 300; x += 1) p.emplace_back(x, 0, 0);
  for (double a = 0; a < M_PI; a += 1.0 / bend_mm)
    p.emplace_back(300 + bend_mm * std::sin(a), bend_mm * (1 - std::cos(a)), 0);
  for (double x = 300; x >= 0; x -= 1) p.emplace_back(x, 2 * bend_mm, 0);
  return p;
}

TEST(SeparatePassesTest, PushesCloseLimbsApartKeepingLengthAndStart) {
  const std::vector<Vector3d> pin = Hairpin(10.0);  // limbs 20 mm apart
  ASSERT_LT(ClosestPass(pin, 75.0), 21.0);
  const std::vector<Vector3d> out = SeparatePasses(pin, 34.0, 75.0);
  EXPECT_GE(ClosestPass(out, 75.0), 33.0);
  EXPECT_NEAR(Length(out), Length(pin), 0.01 * Length(pin));
  EXPECT_LT((out.front() - pin.front()).norm(), 1e-9);
  // the stations are 1 mm apart, and the path stays in its plane
  for (size_t i = 1; i + 1 < out.size(); ++i) EXPECT_NEAR((out[i] - out[i - 1]).norm(), 1.0, 0.05) << i;
  for (const Vector3d& q : out) EXPECT_NEAR(q.z(), 0.0, 1e-6);
}

TEST(SeparatePassesTest, LeavesAPathClearOfItselfAsItIs) {
  const std::vector<Vector3d> pin = Hairpin(25.0);  // limbs 50 mm apart
  const std::vector<Vector3d> out = SeparatePasses(pin, 34.0, 75.0);
  const std::vector<Vector3d> same = Resample(pin, 1.0);
  ASSERT_NEAR(static_cast<double>(out.size()), static_cast<double>(same.size()), 1.0);
  double moved = 0;
  for (size_t i = 0; i < std::min(out.size(), same.size()); ++i) moved = std::max(moved, (out[i] - same[i]).norm());
  EXPECT_LT(moved, 0.5);
}

// a straight 200 mm tube of 20 mm radius without folds, its cross-section
// flattened by the second harmonic at `share`, constant along it
std::vector<double> RingRadii(double share, int ring, LumenProfile* pr) {
  const Centerline cl(std::vector<Vector3d>{{0, 0, 0}, {200, 0, 0}});
  LumenDesign d;
  d.radius_mm.fill(20.0);
  d.lobes[1] = {share, 1e9, M_PI / 2, 1e9, 0.0};  // sin(pi / 2): the whole share everywhere
  const std::vector<Landmark> marks = {{"rectum", 0.0}};
  EXPECT_TRUE(BuildLumenProfile(cl, marks, d, 10.0, 4.0, pr));
  Mesh mesh;
  SweepLumen(cl, *pr, 2.0, 24, &mesh);
  std::vector<double> r;
  for (int k = 0; k < 24; ++k) {
    const Eigen::Vector3f v = mesh.vertices_mm[ring * 24 + k];
    r.push_back(std::hypot(v.y(), v.z()));
  }
  return r;
}

TEST(SweepLumenTest, TheSecondHarmonicFlattensTheCrossSection) {
  LumenProfile pr;
  const std::vector<double> r = RingRadii(0.2, 50, &pr);
  // widest across the harmonic's angle, a share narrower a quarter turn round
  EXPECT_NEAR(r[0], 20.0, 1e-4);
  EXPECT_NEAR(r[12], 20.0, 1e-4);
  EXPECT_NEAR(r[6], 16.0, 1e-4);
  EXPECT_NEAR(r[18], 16.0, 1e-4);
  EXPECT_NEAR(pr.fold_mm[100], 0.0, 1e-9);
}

TEST(SweepLumenTest, TheHarmonicsNeverTakeTheLumenBelowItsNarrowest) {
  LumenProfile pr;
  // asked for 90% of the radius; 60% of the 10 mm above the narrowest is all it gets
  const std::vector<double> r = RingRadii(0.9, 50, &pr);
  EXPECT_NEAR(*std::min_element(r.begin(), r.end()), 20.0 - 6.0, 1e-4);
  EXPECT_NEAR(pr.lobe_share[100][1], 0.3, 1e-9);
}

}  // namespace
}  // namespace colonsim::geometry::internal
