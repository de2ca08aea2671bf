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
  d.rectum_mm = 150;
  d.curl_turn_deg = 240;
  d.curl_radius_mm = 22;
  d.curl_twist_deg = 20;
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

// the longest stretch within [from_mm, to_mm] along which every window_mm
// turns past 90 deg
double LongestAcuteRunMm(const Centerline& c, double from_mm, double to_mm, double window_mm) {
  double run = 0, longest = 0;
  for (double s = from_mm; s <= to_mm; s += 1) {
    const bool acute = c.TangentAt(s - window_mm / 2).dot(c.TangentAt(s + window_mm / 2)) < 0;
    run = acute ? run + 1 : 0;
    longest = std::max(longest, run);
  }
  return longest;
}

// the real colons' proximal sigmoids turn 90-130 deg within 40 mm over 60-140
// mm; the curl past the junction (240 deg on a 22 mm radius, 92 mm of arc)
// does so over most of its length, a corkscrew
TEST(GeneratorLayoutTest, TheSigmoidCurlsPastTheJunction) {
  const Design d = MidDesign();
  const double radius = d.curl_radius_mm, turn = d.curl_turn_deg * M_PI / 180;
  // the curl starts one fillet tangent (60 deg corners) past the junction
  const double start_mm = radius * std::tan(M_PI / 6), arc_mm = radius * turn;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    LayoutMarks marks;
    std::vector<double> arc;
    const Centerline c = Route(d, seed, 0, &marks, &arc);
    const double j = arc[marks.rectosigmoid];
    EXPECT_GE(LongestAcuteRunMm(c, j, j + start_mm + arc_mm, 40), 0.6 * arc_mm) << seed;
    // the twist lifts the curl out of its plane: its ends lie farther apart
    // than on a flat arc of the same radius and turn
    const double flat_chord_mm = 2 * radius * std::sin(turn / 2);
    EXPECT_GT((c.PointAt(j + start_mm + arc_mm) - c.PointAt(j + start_mm)).norm(), flat_chord_mm + 3) << seed;
  }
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

// the path is asked for the design's bends less those its folds will add
// (1.6 m at 7 per metre: 11), never fewer than none
TEST(GeneratorLayoutTest, TheFoldsBendsComeOffThePathsTarget) {
  Design d = MidDesign();
  EXPECT_EQ(TargetBends(d), 11);
  d.folded_bends = 3;
  EXPECT_EQ(TargetBends(d), 8);
  d.folded_bends = 20;
  EXPECT_EQ(TargetBends(d), 0);
}

}  // namespace
}  // namespace colonsim::geometry::internal
