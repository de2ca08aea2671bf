// Lumen detector on synthetic images with known answers, and on rendered
// frames of the inline tube and a generated colon, where the detected lumen
// must agree with where the centreline projects.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../render/tube.h"
#include "colonsim/common/error.h"
#include "colonsim/geometry/io.h"
#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::vision {
namespace {

// a textured wall-like background (grey `level` +- noise) with dark
// ellipses (cx, cy, rx, ry, grey); the corners outside the crop are black
// like a vignette
struct Blob { double cx, cy, rx, ry, grey; };
Image Synthetic(int size, double level, const std::vector<Blob>& blobs, unsigned seed = 1) {
  Image im;
  im.Resize(size, size);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-12, 12);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      double g = level + noise(rng);
      for (const Blob& b : blobs) {
        const double u = (x - b.cx) / b.rx, v = (y - b.cy) / b.ry;
        if (u * u + v * v <= 1) g = b.grey + 0.3 * noise(rng);
      }
      if (std::hypot(x - (size - 1) / 2.0, y - (size - 1) / 2.0) > 0.5 * size * 1.02) g = 0;
      uint8_t* p = &im.rgb[(static_cast<size_t>(y) * size + x) * 3];
      // pinkish: grey value spread over the channels as the renderer's are
      p[0] = static_cast<uint8_t>(std::clamp(g * 1.5, 0.0, 255.0));
      p[1] = static_cast<uint8_t>(std::clamp(g * 0.8, 0.0, 255.0));
      p[2] = static_cast<uint8_t>(std::clamp(g * 0.6, 0.0, 255.0));
    }
  return im;
}

// pixel-set centroid of an ellipse, for the exact expected value
Eigen::Vector2d EllipseCentroid(const Blob& b, int size) {
  Eigen::Vector2d s(0, 0);
  int n = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = (x - b.cx) / b.rx, v = (y - b.cy) / b.ry;
      if (u * u + v * v <= 1) s += Eigen::Vector2d(x, y), ++n;
    }
  return s / n;
}

TEST(LumenDetector, FindsAKnownDarkBlobWithinOnePixel) {
  LumenDetector d{LumenConfig()};
  for (const Blob& b : {Blob{40.3, 80.7, 12, 9, 8}, Blob{63.5, 63.5, 15, 15, 15},
                        Blob{90, 50, 8, 14, 3}}) {
    Image im = Synthetic(128, 150, {b});
    Lumen l = d.Detect(im);
    ASSERT_TRUE(l.detected) << b.cx;
    EXPECT_LT((l.center_px - Eigen::Vector2d(b.cx, b.cy)).norm(), 1.0) << l.center_px.transpose();
    EXPECT_LT((l.center_px - EllipseCentroid(b, 128)).norm(), 1.0);
    const double ld = (Eigen::Vector2d(b.cx, b.cy) - Eigen::Vector2d(63.5, 63.5)).norm() / 64;
    EXPECT_NEAR(l.ld, ld, 1.0 / 64);
    EXPECT_NEAR(l.area_px, M_PI * b.rx * b.ry, 0.25 * M_PI * b.rx * b.ry);
  }
}

TEST(LumenDetector, ChoosesTheDarkestOfTwoRegionsAtAnySize) {
  LumenDetector d{LumenConfig()};
  for (int size : {84, 128, 256}) {
    const double k = size / 128.0;
    Image im = Synthetic(size, 160, {{30 * k, 60 * k, 10 * k, 10 * k, 30},
                                     {90 * k, 70 * k, 10 * k, 10 * k, 5}});
    Lumen l = d.Detect(im);
    ASSERT_TRUE(l.detected) << size;
    EXPECT_LT((l.center_px - Eigen::Vector2d(90 * k, 70 * k)).norm(), 1.0 * k) << size;
  }
}

TEST(LumenDetector, BrightOrLowContrastOrTinyMeansNoLumen) {
  LumenDetector d{LumenConfig()};
  EXPECT_FALSE(d.Detect(Synthetic(128, 200, {})).detected);  // bright wall, black corners
  EXPECT_FALSE(d.Detect(Synthetic(128, 60, {})).detected);   // dim but uniform
  // a shadow, not a lumen: grey 60 on 220 is darker but not dark
  EXPECT_FALSE(d.Detect(Synthetic(128, 220, {{64, 64, 15, 15, 60}})).detected);
  // dark but tiny (below min_area)
  EXPECT_FALSE(d.Detect(Synthetic(128, 150, {{64, 64, 3, 3, 5}})).detected);
  Lumen none = d.Detect(Synthetic(128, 200, {}));
  EXPECT_EQ(none.ld, 1.0);
  for (uint8_t v : d.region_mask()) ASSERT_EQ(v, 0);
  Image bad;
  bad.width = 10;
  bad.height = 10;
  EXPECT_THROW(d.Detect(bad), Error);
}

TEST(LumenDetector, ShippedConfigReadsCompletely) {
  Config cfg = Config::LoadFile(std::string(COLONSIM_ROOT) + "/configs/lumen.yaml");
  LumenConfig c = FromConfig(cfg);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  EXPECT_DOUBLE_EQ(c.crop_diameter, 1.0);
  EXPECT_THROW(FromConfig(Config::LoadString("threshold_min: 50\nthreshold_max: 40", "t")),
               Error);
}

TEST(LumenDetector, RenderedTubeDownTheAxisCentralAtTheWallNot) {
  testing::Tube tube = testing::MakeTube(400, 25, 0, 0.2);
  render::Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, render::CameraConfig());
  LumenDetector d{LumenConfig()};
  Lumen axis = d.Detect(r.Render(render::LookAlong(tube.Point(60), tube.Tangent(60))));
  ASSERT_TRUE(axis.detected);
  EXPECT_LT(axis.ld, 0.08);
  geometry::Pose wall = render::LookAlong(Eigen::Vector3d(10, 0, 100), Eigen::Vector3d(1, 0, 0));
  Lumen w = d.Detect(r.Render(wall));
  EXPECT_TRUE(!w.detected || w.ld > 0.5) << w.ld;
}

// the detected lumen against the centreline's projection (its points 60-160 mm
// ahead: the visible one depends on how far the view reaches round a bend)
template <typename PointAt>
double DistanceToCenterlinePx(const Lumen& l, const geometry::Pose& pose, double arc,
                              PointAt point_at, double max_arc) {
  Eigen::Vector2d px;
  render::CameraConfig c;
  double best = 1e9;
  for (double ahead = 60; ahead <= 160 && arc + ahead <= max_arc; ahead += 10)
    if (render::ProjectPoint(c, 128, 128, pose, point_at(arc + ahead), &px))
      best = std::min(best, (px - l.center_px).norm());
  return best;
}

TEST(LumenDetector, RenderedCurvedTubeAgreesWithTheCentrelineProjection) {
  testing::Tube tube = testing::MakeTube(600, 25, 250, 0.2);
  render::Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, render::CameraConfig());
  LumenDetector d{LumenConfig()};
  for (double s : {50.0, 150.0, 250.0}) {
    geometry::Pose pose = render::LookAlong(tube.Point(s), tube.Tangent(s));
    Lumen l = d.Detect(r.Render(pose));
    ASSERT_TRUE(l.detected) << s;
    EXPECT_GT(l.ld, 0.1) << s;  // the bend puts the lumen off centre
    EXPECT_LT(DistanceToCenterlinePx(l, pose, s, [&](double a) { return tube.Point(a); }, 600), 12)
        << s;
  }
}

TEST(LumenDetector, RenderedGeneratedColonAgreesWithTheCentrelineProjection) {
  geometry::ColonModel colon = geometry::LoadNamedColon("C1");
  render::Renderer r(colon.mesh, colon.vertex_arc_mm, 128, 128, render::CameraConfig());
  LumenDetector d{LumenConfig()};
  int detected = 0, agree = 0, n = 0;
  for (double f = 0.05; f < 0.95; f += 0.05, ++n) {
    const double arc = f * colon.centerline.length_mm();
    geometry::Pose pose = render::CenterlineView(colon.centerline, arc);
    Lumen l = d.Detect(r.Render(pose));
    if (!l.detected) continue;
    ++detected;
    const double dist = DistanceToCenterlinePx(
        l, pose, arc, [&](double a) { return colon.centerline.PointAt(a); },
        colon.centerline.length_mm());
    agree += dist < 16;  // an eighth of the width
  }
  EXPECT_GE(detected, 0.8 * n);
  EXPECT_GE(agree, 0.8 * detected);
}

TEST(DrawLumenOverlay, MarksTheLumenOnALargerFrame) {
  LumenDetector d{LumenConfig()};
  Image small = Synthetic(128, 150, {{96, 32, 10, 10, 5}});
  Lumen l = d.Detect(small);
  ASSERT_TRUE(l.detected);
  Image frame = Synthetic(1024, 150, {});
  const Image before = frame;
  DrawLumenOverlay(frame, l, 128, &d.region_mask());
  // P_L at (96, 32) in the 128 image is (772, 260) in the frame: green there
  const uint8_t* p = frame.Pixel(772, 260);
  EXPECT_GT(p[1], p[0]);
  EXPECT_GT(p[1], 150);
  EXPECT_NE(frame.rgb, before.rgb);
  Image again = before;
  DrawLumenOverlay(again, Lumen(), 128);  // "no lumen": still draws, does not crash
  EXPECT_NE(again.rgb, before.rgb);
}

}  // namespace
}  // namespace colonsim::vision
