#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "colonsim/common/error.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/insufflate.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/shape_stats.h"
#include "colonsim/geometry/stats.h"
#include "generator_internal.h"

namespace colonsim::geometry {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ColonModel Realistic(uint64_t seed) {
  RealisticParams p;
  p.seed = seed;
  return GenerateRealisticColon(p, "r" + std::to_string(seed));
}

// the widest wall distance of the vertices nearest each 1 mm station
std::vector<double> OuterRadius(const ColonModel& m) {
  std::vector<double> r(static_cast<size_t>(m.centerline.length_mm()) + 2, 0.0);
  for (size_t v = 0; v < m.vertex_arc_mm.size(); ++v) {
    const size_t at = std::min(r.size() - 1, static_cast<size_t>(std::lround(m.vertex_arc_mm[v])));
    r[at] = std::max(r[at], static_cast<double>(m.vertex_radius_mm[v]));
  }
  return r;
}

TEST(GeneratorRealisticTest, ShippedModelsStayByteIdentical) {
  const fs::path dir = fs::temp_directory_path() / "colonsim_generator_realistic_test";
  for (int k = 0; k < 4; ++k) {
    const std::string name = "C" + std::to_string(k);
    SaveColon(GenerateColon(NamedColonParams(k), name), dir.string());
    for (const char* suffix : {".ply", "_centerline.csv", "_landmarks.csv"}) {
      const fs::path shipped = fs::path(COLONSIM_ROOT) / "assets/colons" / (name + suffix);
      EXPECT_TRUE(Bytes(dir / (name + suffix)) == Bytes(shipped)) << shipped;
    }
  }
  fs::remove_all(dir);
}

TEST(GeneratorRealisticTest, ColonsAreClosedWideAndClearOfThemselves) {
  int inflated = 0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    RealisticParams p;
    p.seed = seed;
    p.insufflation.enabled = false;
    p.collapsed_stretches_hi = 0;  // they narrow the lumen on purpose (CollapsedStretchesPressOnTheCapsule)
    p.sack_depth_lo_mm = p.sack_depth_hi_mm = 0;  // it widens a bend on purpose (TheSackBulges...)
    ColonModel m = GenerateRealisticColon(p, "swept");
    EXPECT_TRUE(IsClosed(m.mesh)) << seed;
    ASSERT_EQ(m.landmarks.size(), 8u);
    EXPECT_EQ(m.landmarks.front().name, "rectum");
    EXPECT_EQ(m.landmarks.back().name, "caecum");
    for (size_t i = 1; i < m.landmarks.size(); ++i) EXPECT_GT(m.landmarks[i].arc_mm, m.landmarks[i - 1].arc_mm);
    // the free lumen (folds count) holds the 14 mm capsule everywhere
    const float narrowest = *std::min_element(m.radius_profile_mm.begin(), m.radius_profile_mm.end());
    EXPECT_GE(narrowest, 7.0f) << seed;
    // passes of the swept tube farther apart along it than half a turn of
    // its widest radius keep their walls apart: centre distance >= both radii
    const std::vector<double> r = OuterRadius(m);
    const double widest = *std::max_element(r.begin(), r.end());
    const auto& cl = m.centerline;
    int touching = 0;
    for (size_t i = 0; i < r.size(); i += 3)
      for (size_t j = i + 3; j < r.size(); j += 3) {
        if (j - i < 1.2 * M_PI * widest) continue;
        touching += (cl.PointAt(i) - cl.PointAt(j)).norm() < r[i] + r[j];
      }
    EXPECT_EQ(touching, 0) << seed;
    // insufflated as a collapsed CT colon: wider, held off its other loops,
    // no triangle turned over or crossing another that did not at rest; a
    // swept colon already as wide as an inflated one is left as it is
    const InsufflationConfig inflate = RealisticParams{}.insufflation;
    const InsufflationReport ins = Insufflate(m, inflate);
    inflated += ins.applied;
    if (ins.applied)
      EXPECT_GT(ins.after.median_mm, ins.before.median_mm + 4) << seed;
    else
      EXPECT_GE(MeasureRadii(m).median_mm, inflate.inflated_median_mm) << seed;
    EXPECT_EQ(ins.flipped_triangles, 0) << seed;
    EXPECT_EQ(ins.new_crossings, 0) << seed;
    EXPECT_EQ(ins.loop_gap_violations, 0) << seed;
    EXPECT_TRUE(IsClosed(m.mesh)) << seed;
    p.insufflation = inflate;
    const ColonModel generated = GenerateRealisticColon(p, "inflated");
    ASSERT_EQ(generated.mesh.vertices_mm.size(), m.mesh.vertices_mm.size());
    EXPECT_EQ(generated.mesh.vertices_mm[100], m.mesh.vertices_mm[100]) << "the generator insufflates as Insufflate does";
  }
  EXPECT_GE(inflated, 4) << "most swept colons are narrower than inflated ones";
}

// loops pressed together, as in the collapsed real colons (narrowest free
// lumen 6.9-8.7 mm): passes all held apart for two 8 mm lumens, the low end
// of the default range, narrow the lumen below 10 mm, and insufflation still
// keeps the wall whole
TEST(GeneratorRealisticTest, LoopsPressedTogetherStayClosedAndClear) {
  int narrowed = 0;
  for (uint64_t seed = 1; seed < 5; ++seed) {
    RealisticParams p;
    p.seed = seed;
    p.pass_radius_hi_mm = p.pass_radius_lo_mm;
    p.insufflation.enabled = false;
    p.collapsed_stretches_hi = 0;
    ColonModel m = GenerateRealisticColon(p, "pressed");
    EXPECT_TRUE(IsClosed(m.mesh)) << seed;
    const float narrowest = *std::min_element(m.radius_profile_mm.begin(), m.radius_profile_mm.end());
    EXPECT_GE(narrowest, 7.0f) << seed;
    narrowed += narrowest < 10;
    const InsufflationReport ins = Insufflate(m, RealisticParams{}.insufflation);
    EXPECT_EQ(ins.flipped_triangles, 0) << seed;
    EXPECT_EQ(ins.new_crossings, 0) << seed;
    EXPECT_EQ(ins.loop_gap_violations, 0) << seed;
    EXPECT_TRUE(IsClosed(m.mesh)) << seed;
  }
  EXPECT_GE(narrowed, 1);
}

// the largest turn of the centreline within `over_mm` of arc (deg)
double MaxTurnDeg(const Centerline& c, double over_mm) {
  double most = 0;
  for (double s = 0; s + over_mm <= c.length_mm(); s += 1.0)
    most = std::max(most, std::acos(std::clamp(c.TangentAt(s).dot(c.TangentAt(s + over_mm)), -1.0, 1.0)));
  return most * 180 / M_PI;
}

// collapsed stretches, as in the real colons' sigmoids (nearest vertex 6.1-7.4
// mm from the centreline): the same colon with them open differs only there;
// its wall shrinks as a whole, so its folds stay: where it has shrunk most,
// the nearest tenth lies at 0.55-0.85 of the median distance (the real
// sigmoids' 0.6-0.8; a wall pressed onto a smooth tube, 0.9 and more); in
// most colons the free lumen narrows into the real colons' range (narrowest
// 6.9-8.7 mm; 9-13 mm without stretches), in some below the capsule's 7 mm
// radius; the narrowed lumen folds to and fro, so its centreline turns
// within 20 mm past the 80 deg the unfolded family's never pass (the real
// sigmoids' 106-126 deg), and the centreline's length grows by what the
// folding adds, the landmarks past it moved on by as much
TEST(GeneratorRealisticTest, CollapsedStretchesPressOnTheCapsule) {
  int pressing = 0, narrower = 0, folded = 0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    RealisticParams p;
    p.seed = seed;
    const ColonModel m = GenerateRealisticColon(p, "collapsed");
    // the same stretches, capped wider than any wall: nothing narrows or
    // folds, and the design, which counts the folds among its bends, is the same
    p.collapsed_radius_lo_mm = p.collapsed_radius_hi_mm = 100;
    const ColonModel open = GenerateRealisticColon(p, "open");
    ASSERT_EQ(m.mesh.vertices_mm.size(), open.mesh.vertices_mm.size());
    EXPECT_TRUE(IsClosed(m.mesh)) << seed;
    const double sigmoid_mm = open.landmarks[1].arc_mm, descending_mm = open.landmarks[2].arc_mm;
    const double caecum_mm = open.landmarks[7].arc_mm;
    int moved = 0, moved_in_sigmoid = 0;
    std::vector<double> shrunk_mm;  // distances of the vertices that shrank to under 70%
    for (size_t v = 0; v < m.mesh.vertices_mm.size(); ++v) {
      if ((m.mesh.vertices_mm[v] - open.mesh.vertices_mm[v]).norm() < 1e-4) continue;
      ++moved;
      const double s = open.vertex_arc_mm[v];
      EXPECT_GE(s, sigmoid_mm) << seed;
      EXPECT_LE(s, caecum_mm - 100 + 15) << seed;
      moved_in_sigmoid += s < descending_mm + 15;
      if (m.vertex_radius_mm[v] < 0.7 * open.vertex_radius_mm[v]) shrunk_mm.push_back(m.vertex_radius_mm[v]);
    }
    if (moved > 0) {
      EXPECT_GT(moved_in_sigmoid, 0) << seed;
    }
    if (shrunk_mm.size() > 100) {
      std::sort(shrunk_mm.begin(), shrunk_mm.end());
      const double spread = shrunk_mm[shrunk_mm.size() / 10] / shrunk_mm[shrunk_mm.size() / 2];
      EXPECT_GT(spread, 0.55) << seed;
      EXPECT_LT(spread, 0.85) << seed;
    }
    const double added_mm = m.centerline.length_mm() - open.centerline.length_mm();
    EXPECT_GE(added_mm, -0.5) << seed;
    EXPECT_NEAR(m.landmarks[1].arc_mm, open.landmarks[1].arc_mm, 0.5) << seed;
    EXPECT_NEAR(m.landmarks[7].arc_mm - open.landmarks[7].arc_mm, added_mm, 1.0) << seed;
    EXPECT_LT(MaxTurnDeg(open.centerline, 20), 85) << seed;
    folded += MaxTurnDeg(m.centerline, 20) > 100;
    const float narrowest = *std::min_element(m.radius_profile_mm.begin(), m.radius_profile_mm.end());
    pressing += narrowest < 8.7f;
    narrower += narrowest < 7.0f;
  }
  EXPECT_GE(pressing, 3);
  EXPECT_GE(narrower, 1);
  EXPECT_GE(folded, 2);
}

// a fold counts as an acute bend when its axis swings more than 90 deg to
// and fro: never for folds of at most 45 deg either side, for every
// stretch when they all fold further (0.6 x 75 = 45 deg at least), and no
// more than a colon's stretches
TEST(GeneratorRealisticTest, SharpFoldsCountAsAcuteBends) {
  int some = 0, every = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    RealisticParams p{.seed = seed};
    p.collapsed_fold_deg_hi = 45;
    EXPECT_EQ(internal::AcutelyFoldedStretches(p), 0) << seed;
    p.collapsed_fold_deg_hi = 75;
    const int most = internal::AcutelyFoldedStretches(p);
    p.collapsed_fold_deg_hi = 65;
    const int sharp = internal::AcutelyFoldedStretches(p);
    EXPECT_LE(most, p.collapsed_stretches_hi) << seed;
    EXPECT_LE(sharp, most) << seed;
    some += sharp > 0 && sharp < most;
    every += most == p.collapsed_stretches_hi;
  }
  EXPECT_GT(some, 0);
  EXPECT_GT(every, 0);
}

// the rectosigmoid sack: only the first bend of the curl moves, outwards,
// by at most the drawn depth, most in some colons; no moved vertex comes
// nearer another pass's wall than the clearance (or than it was)
TEST(GeneratorRealisticTest, TheSackBulgesTheFirstBendClearOfOtherPasses) {
  double deepest = 0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    RealisticParams p{.seed = seed};
    p.collapsed_stretches_hi = 0;
    RealisticParams flat = p;
    flat.sack_depth_lo_mm = flat.sack_depth_hi_mm = 0;
    const ColonModel m = GenerateRealisticColon(p, "sack");
    const ColonModel open = GenerateRealisticColon(flat, "open");
    ASSERT_EQ(m.mesh.vertices_mm.size(), open.mesh.vertices_mm.size());
    EXPECT_TRUE(IsClosed(m.mesh)) << seed;
    const double bend_mm = open.landmarks[1].arc_mm + 20;
    for (size_t v = 0; v < m.mesh.vertices_mm.size(); ++v) {
      const Eigen::Vector3d at = m.mesh.vertices_mm[v].cast<double>(), was = open.mesh.vertices_mm[v].cast<double>();
      const double moved_mm = (at - was).norm();
      if (moved_mm < 1e-4) continue;
      const double s = open.vertex_arc_mm[v];
      EXPECT_GT(s, bend_mm - 50) << seed;
      EXPECT_LT(s, bend_mm + 40) << seed;
      const Eigen::Vector3d c = open.centerline.PointAt(s);
      EXPECT_GT((at - c).norm(), (was - c).norm()) << seed << " vertex " << v;
      EXPECT_LE(moved_mm, p.sack_depth_hi_mm + 1e-3) << seed;
      deepest = std::max(deepest, moved_mm);
      for (size_t u = 0; u < m.mesh.vertices_mm.size(); ++u) {
        if (std::abs(open.vertex_arc_mm[u] - s) <= 120) continue;
        const Eigen::Vector3d other = open.mesh.vertices_mm[u].cast<double>();
        EXPECT_GE((at - other).norm(), std::min(p.clearance_mm, (was - other).norm()) - 1e-3) << seed;
      }
    }
  }
  EXPECT_GT(deepest, RealisticParams{}.sack_depth_lo_mm * 0.5);
}

// a long colon of few flexures (2.3-2.4 m at 3 per metre asks for 7) keeps
// about that many (6-9) in most colons: its long sigmoid and transverse colon,
// winding between few corners, would otherwise turn past 90 deg in 40 mm far
// more often (11-15 in 5 of these 6 when the first shape of 6 or more is kept)
TEST(GeneratorRealisticTest, AcuteBendsFollowTheDesignsRate) {
  int kept = 0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    RealisticParams p;
    p.seed = seed;
    p.length_lo_mm = 2300;
    p.length_hi_mm = 2400;
    p.bends_per_m_lo = p.bends_per_m_hi = 3;
    const int bends = ComputeShapeStats(GenerateRealisticColon(p, "few")).acute_bends;
    EXPECT_GE(bends, 6) << seed;
    kept += bends <= 9;
  }
  EXPECT_GE(kept, 4);
}

TEST(GeneratorRealisticTest, SameSeedSameColonOtherSeedOtherColon) {
  const ColonModel a = Realistic(11), b = Realistic(11), c = Realistic(12);
  ASSERT_EQ(a.mesh.vertices_mm.size(), b.mesh.vertices_mm.size());
  for (size_t i = 0; i < a.mesh.vertices_mm.size(); ++i) ASSERT_EQ(a.mesh.vertices_mm[i], b.mesh.vertices_mm[i]);
  EXPECT_NE(a.centerline.length_mm(), c.centerline.length_mm());
}

// Pearson correlation of two equally long samples
double Correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i] / n, my += y[i] / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxy / std::sqrt(sxx * syy);
}

// the largest extent of the centreline along x, y and z (mm)
Eigen::Vector3d Span(const Centerline& c) {
  Eigen::Vector3d lo = c.PointAt(0), hi = lo;
  for (double s = 0; s <= c.length_mm(); s += 2.0) {
    lo = lo.cwiseMin(c.PointAt(s));
    hi = hi.cwiseMax(c.PointAt(s));
  }
  return hi - lo;
}

TEST(GeneratorRealisticTest, DistributionCoversThePublishedPopulations) {
  std::vector<double> length, bends, tortuosity, winding;
  for (uint64_t seed = 100; seed < 130; ++seed) {
    const ColonModel m = Realistic(seed);
    const ShapeStats s = ComputeShapeStats(m);
    length.push_back(s.length_mm);
    bends.push_back(s.acute_bends);
    tortuosity.push_back(s.tortuosity);
    for (const auto& seg : s.segments)
      if (seg.name == "descending" || seg.name == "ascending") winding.push_back(seg.tortuosity);
    // an adult abdomen and pelvis: about 40 x 50 x 32 cm with the lumen
    const Eigen::Vector3d span = Span(m.centerline);
    EXPECT_LE(span.x(), 400.0) << seed;
    EXPECT_LE(span.y(), 500.0) << seed;
    EXPECT_LE(span.z(), 320.0) << seed;
  }
  const Distribution l = Summarise(length), b = Summarise(bends), w = Summarise(winding);
  // collapsed and insufflated colons both: the 10-90% range holds the CT
  // colonography population of Utano et al. 2021 (150.3 +- 18.5 cm) and
  // reaches the insufflated mean of Khashab et al. 2009 (189.5 cm)
  EXPECT_LE(l.p10, 1503.0 - 185.0);
  EXPECT_GE(l.p90, 1503.0 + 185.0);
  EXPECT_GE(*std::max_element(length.begin(), length.end()), 1895.0);
  // Khashab 2009: 10.9 +- 2.4 acute-angle flexures
  EXPECT_LE(b.p10, 10.9 - 2.4);
  EXPECT_GE(b.p90, 10.9);
  EXPECT_GE(b.p90 - b.p10, 2 * 2.4);
  // the abdomen does not grow with the colon: longer colons fold more
  EXPECT_GT(Correlation(length, tortuosity), 0.5);
  // the descending and ascending colons wind, some of them clearly
  EXPECT_LT(w.p10, 1.15);
  EXPECT_GT(w.p90, 1.2);
}

// the real colons' rectums turn 20-130 deg in every 40 mm of their first
// 150 mm; a straight rectum teaches a policy nothing of the first bends
TEST(GeneratorRealisticTest, TheRectumWinds) {
  for (uint64_t seed = 0; seed < 6; ++seed) {
    const ColonModel m = Realistic(seed);
    double most_deg = 0;
    for (double s = 20; s <= 130; s += 10) {
      const Eigen::Vector3d a = m.centerline.TangentAt(s - 20), b = m.centerline.TangentAt(s + 20);
      most_deg = std::max(most_deg, std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180 / M_PI);
    }
    EXPECT_GT(most_deg, 35.0) << seed;
    // and its first 300 mm turn more than 200 deg in all (over 10 mm chords;
    // the real colons: 859-898)
    std::vector<Eigen::Vector3d> p;
    for (double s = 0; s <= 300; s += 1) p.push_back(m.centerline.PointAt(s));
    EXPECT_GT(MaxTurning(Centerline(p), 300), 200.0) << seed;
  }
}

TEST(GeneratorRealisticTest, ColonSpecsNameASeed) {
  uint64_t seed = 0;
  EXPECT_TRUE(ParseGeneratedSpec("gen:realistic:42", &seed));
  EXPECT_EQ(seed, 42u);
  EXPECT_FALSE(ParseGeneratedSpec("C1", &seed));
  EXPECT_FALSE(ParseGeneratedSpec("../shared/data/ct00090.ply", &seed));
  EXPECT_THROW(ParseGeneratedSpec("gen:realistic:", &seed), colonsim::Error);
  EXPECT_THROW(ParseGeneratedSpec("gen:smooth:3", &seed), colonsim::Error);
  EXPECT_THROW(ParseGeneratedSpec("gen:realistic:-3", &seed), colonsim::Error);
  const ColonModel m = LoadNamedColon("gen:realistic:5");
  EXPECT_EQ(m.centerline.length_mm(), Realistic(5).centerline.length_mm());
}

}  // namespace
}  // namespace colonsim::geometry
