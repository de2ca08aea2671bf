// The realistic family's path steps (src/geometry/generator_tube.cc).
#include <gtest/gtest.h>

#include <Eigen/Core>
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

}  // namespace
}  // namespace colonsim::geometry::internal
