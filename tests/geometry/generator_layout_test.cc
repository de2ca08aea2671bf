#include "generator_layout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "colonsim/geometry/colon.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry::internal {
namespace {

// a mid-sized design: 1.6 m, 7 acute bends per metre, an N sigmoid
Design MidDesign() {
  Design d{};
  d.length_mm = 1600;
  d.bends_per_m = 7;
  d.descending_mm = 220;
  d.ascending_mm = 220;
  d.descending_wind = 1.2;
  d.ascending_wind = 1.2;
  d.body_scale = 0.95;
  d.sigmoid_share = 0.5;
  d.sigmoid_alpha = false;
  d.transverse_loop = false;
  return d;
}

Centerline Route(const Design& d, uint64_t seed, double correction_mm, LayoutMarks* marks,
                 std::vector<double>* corner_arc) {
  Rng rng(seed);
  const std::vector<Corner> k = Layout(d, correction_mm, 0, rng, marks);
  return Centerline(Resample(FilletPath(k, corner_arc), 1.0));
}

double MostTurnDeg(const Centerline& c, double from_mm, double to_mm, double window_mm) {
  double most = 0;
  for (double s = from_mm + window_mm / 2; s <= to_mm - window_mm / 2; s += 2) {
    const double dot = c.TangentAt(s - window_mm / 2).dot(c.TangentAt(s + window_mm / 2));
    most = std::max(most, std::acos(std::clamp(dot, -1.0, 1.0)) * 180 / M_PI);
  }
  return most;
}

// the real colons' rectums turn 119-138 deg within 40 mm of their first 150
// mm; the route's three lateral flexures turn it well past a gentle curve
TEST(GeneratorLayoutTest, TheRectumWindsThroughItsFlexures) {
  double sum_deg = 0;
  const int seeds = 8;
  for (uint64_t seed = 0; seed < seeds; ++seed) {
    LayoutMarks marks;
    std::vector<double> arc;
    const Centerline c = Route(MidDesign(), seed, 0, &marks, &arc);
    const double most_deg = MostTurnDeg(c, 0, 150, 40);
    EXPECT_GT(most_deg, 35.0) << seed;
    sum_deg += most_deg;
    // the rectosigmoid junction ends the rectum about 150 mm up
    EXPECT_GT(arc[marks.rectosigmoid], 140.0) << seed;
    EXPECT_LT(arc[marks.rectosigmoid], 260.0) << seed;
  }
  EXPECT_GT(sum_deg / seeds, 60.0);
}

TEST(GeneratorLayoutTest, LandmarksRunInOrderAndCorrectionLengthens) {
  LayoutMarks marks;
  std::vector<double> arc;
  const Centerline c = Route(MidDesign(), 3, 0, &marks, &arc);
  EXPECT_LT(arc[marks.rectosigmoid], arc[marks.descending]);
  EXPECT_LT(arc[marks.descending], arc[marks.splenic]);
  EXPECT_LT(arc[marks.splenic], arc[marks.hepatic]);
  EXPECT_LT(arc[marks.hepatic], c.length_mm());
  // the route is about the design's length, and the correction adds to its
  // redundant segments
  EXPECT_NEAR(c.length_mm(), 1600, 250);
  LayoutMarks more_marks;
  std::vector<double> more_arc;
  const Centerline longer = Route(MidDesign(), 3, 200, &more_marks, &more_arc);
  EXPECT_GT(longer.length_mm(), c.length_mm() + 100);
  EXPECT_GE(CountAcuteBends(c), 4);
}

}  // namespace
}  // namespace colonsim::geometry::internal
