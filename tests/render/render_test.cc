// Golden-property tests of the endoscope camera on an inline tube: where the
// dark lumen appears, which way the image is oriented, that vertex updates
// move the image, and that renderers on two threads agree with one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <thread>
#include <vector>

#include "colonsim/common/config.h"
#include "colonsim/common/error.h"
#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"
#include "tube.h"

namespace colonsim::render {
namespace {

using testing::MakeTube;
using testing::Tube;

double Grey(const Image& im, int x, int y) {
  const uint8_t* p = im.Pixel(x, y);
  return 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
}

// the darkest spot: minimum of the image box-blurred over 1/8 of its width,
// inside the circle the vignette leaves alone
Eigen::Vector2d DarkestSpot(const Image& im, double* value = nullptr) {
  const int w = im.width, h = im.height, k = std::max(1, w / 16), step = std::max(1, w / 64);
  double best = 1e9;
  Eigen::Vector2d at(0, 0);
  for (int y = k; y < h - k; y += step) {
    for (int x = k; x < w - k; x += step) {
      if (std::hypot(x - w / 2.0, y - h / 2.0) > 0.45 * w) continue;
      double s = 0;
      int n = 0;
      for (int dy = -k; dy <= k; dy += step)
        for (int dx = -k; dx <= k; dx += step, ++n) s += Grey(im, x + dx, y + dy);
      if (s / n < best) best = s / n, at = Eigen::Vector2d(x, y);
    }
  }
  if (value) *value = best;
  return at;
}

double MeanGrey(const Image& im, double cx, double cy, double radius) {
  double s = 0;
  int n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (std::hypot(x - cx, y - cy) <= radius) s += Grey(im, x, y), ++n;
  return s / n;
}

double MeanAbsDiff(const Image& a, const Image& b) {
  double s = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) s += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  return s / a.rgb.size();
}

// 8x8 block means of the grey image (16 x 16 blocks) of two 128 px views
// of the inline tube, from the original shader (every uniform read per
// pixel, mottle per pixel; commit f5f63d0): pins the look, since the
// shaders have been rewritten for speed
constexpr uint8_t kReferenceBlocks[2][256] = {
    {
        27, 25, 24, 33, 40, 46, 46, 48, 48, 47, 45, 40, 32, 22, 23, 26,
        25, 25, 36, 43, 44, 46, 44, 44, 45, 45, 45, 43, 40, 32, 22, 23,
        23, 35, 42, 44, 42, 38, 37, 39, 40, 38, 39, 39, 40, 38, 32, 22,
        30, 40, 42, 39, 36, 39, 40, 41, 40, 39, 37, 34, 36, 38, 37, 28,
        37, 40, 38, 34, 38, 35, 26, 20, 20, 26, 34, 36, 32, 36, 38, 35,
        39, 40, 34, 35, 34, 18, 14, 12, 12, 13, 17, 32, 33, 33, 38, 37,
        39, 37, 32, 36, 24, 14, 10, 6, 7, 10, 13, 22, 35, 32, 37, 39,
        38, 35, 32, 36, 19, 12, 7, 2, 2, 7, 14, 18, 35, 32, 36, 39,
        38, 33, 32, 35, 18, 13, 7, 2, 2, 7, 14, 18, 35, 32, 36, 39,
        39, 37, 32, 35, 24, 14, 9, 6, 6, 10, 14, 23, 35, 32, 36, 39,
        38, 39, 33, 34, 33, 17, 13, 12, 12, 13, 17, 32, 34, 34, 39, 38,
        36, 39, 37, 33, 36, 32, 22, 16, 16, 23, 32, 36, 33, 36, 39, 33,
        30, 37, 40, 37, 33, 35, 35, 33, 33, 34, 34, 33, 36, 40, 38, 29,
        22, 32, 39, 40, 37, 35, 33, 34, 33, 33, 35, 37, 40, 39, 32, 22,
        23, 23, 31, 37, 39, 38, 39, 38, 38, 39, 37, 39, 39, 32, 23, 22,
        25, 22, 21, 25, 35, 38, 41, 40, 41, 40, 40, 34, 29, 21, 21, 23,
    },
    {
        20, 33, 51, 68, 84, 90, 124, 181, 236, 216, 179, 150, 139, 129, 106, 77,
        25, 42, 63, 81, 91, 105, 134, 189, 254, 247, 191, 158, 151, 150, 141, 110,
        32, 47, 70, 87, 95, 114, 132, 193, 255, 253, 201, 158, 156, 159, 159, 137,
        39, 51, 74, 98, 108, 114, 130, 190, 255, 255, 204, 160, 163, 168, 170, 152,
        46, 55, 75, 94, 108, 110, 127, 182, 255, 255, 205, 163, 166, 174, 177, 158,
        49, 57, 71, 92, 107, 112, 125, 179, 255, 255, 201, 162, 167, 178, 179, 160,
        55, 58, 63, 81, 109, 114, 123, 178, 255, 254, 194, 161, 168, 181, 178, 160,
        55, 58, 60, 85, 108, 116, 124, 183, 255, 250, 185, 161, 168, 182, 175, 159,
        54, 56, 67, 87, 107, 114, 124, 184, 255, 241, 176, 160, 167, 179, 171, 156,
        49, 55, 62, 89, 104, 112, 127, 184, 254, 222, 166, 157, 166, 176, 166, 152,
        45, 54, 68, 88, 94, 113, 130, 186, 235, 195, 157, 156, 164, 172, 160, 144,
        39, 53, 72, 92, 103, 112, 133, 185, 205, 180, 152, 154, 161, 167, 153, 140,
        35, 52, 74, 93, 103, 112, 138, 181, 185, 160, 150, 151, 158, 160, 146, 127,
        30, 48, 69, 86, 99, 113, 144, 178, 171, 159, 148, 149, 153, 152, 132, 104,
        26, 41, 59, 74, 89, 112, 149, 172, 165, 155, 143, 144, 144, 136, 105, 76,
        21, 33, 46, 59, 73, 109, 149, 163, 157, 145, 133, 131, 126, 107, 78, 50,
    },
};

geometry::Pose AxisPose(const Tube& t, double s) {
  return LookAlong(t.Point(s), t.Tangent(s), Eigen::Vector3d(0, 1, 0));
}

TEST(Renderer, LookingDownTheLumenTheDarkestSpotIsCentral) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  const Image& im = r.Render(AxisPose(tube, 60));
  ASSERT_EQ(im.width, 128);
  ASSERT_EQ(im.rgb.size(), 128u * 128 * 3);
  double dark = 0;
  Eigen::Vector2d spot = DarkestSpot(im, &dark);
  EXPECT_LT((spot - Eigen::Vector2d(63.5, 63.5)).norm(), 8.0) << spot.transpose();
  EXPECT_LT(dark, 20.0);
  // the near wall at the rim is lit: pink, red above green above blue
  const uint8_t* rim = im.Pixel(64, 110);
  EXPECT_GT(rim[0], 40);  // well above the lumen's 20
  EXPECT_GT(rim[0], rim[1]);
  EXPECT_GE(rim[1], rim[2]);
}

TEST(Renderer, FacingTheWallTheCentreIsBrightAndTheDarkestSpotIsNot) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  Image axis = r.Render(AxisPose(tube, 100));
  // from 10 mm off the axis, looking at the near wall (15 mm away)
  geometry::Pose wall = LookAlong(Eigen::Vector3d(10, 0, 100), Eigen::Vector3d(1, 0, 0),
                                  Eigen::Vector3d(0, 1, 0));
  const Image& im = r.Render(wall);
  EXPECT_GT(MeanGrey(im, 63.5, 63.5, 20), 4 * MeanGrey(axis, 63.5, 63.5, 20));
  double dark = 0;
  Eigen::Vector2d spot = DarkestSpot(im, &dark);
  EXPECT_GT((spot - Eigen::Vector2d(63.5, 63.5)).norm(), 30.0) << spot.transpose();
}

TEST(Renderer, ImageAxesFollowTheBodyFrame) {
  // a bulge of the wall on the body's +x (right) side, then on +y (down):
  // the near, lit wall shows up on the right half, then the bottom half
  Tube tube = MakeTube(400, 25);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 64, 64, CameraConfig());
  const geometry::Pose pose = AxisPose(tube, 40);
  const Eigen::Vector3d right = pose.Right(), down = pose.Down();
  for (const Eigen::Vector3d& side : {right, down}) {
    std::vector<Eigen::Vector3f> v = tube.mesh.vertices_mm;
    for (auto& p : v) {
      Eigen::Vector3d q = p.cast<double>();
      const double radial = q.x() * side.x() + q.y() * side.y();
      if (q.z() > 50 && q.z() < 90 && radial > 15) q -= 15 * side;  // push that side inwards
      p = q.cast<float>();
    }
    r.UpdateVertices(v);
    const Image& im = r.Render(pose);
    double plus = 0, minus = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const double c = side == right ? x - 31.5 : y - 31.5;
        (c > 0 ? plus : minus) += Grey(im, x, y);
      }
    EXPECT_GT(plus, 1.2 * minus) << (side == right ? "right" : "down");
  }
}

TEST(Renderer, VertexUpdateMovesTheImageAndRestoringItRestoresIt) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  const geometry::Pose pose = AxisPose(tube, 40);
  Image rest = r.Render(pose);
  std::vector<Eigen::Vector3f> v = tube.mesh.vertices_mm;
  for (auto& p : v)  // a constriction 40-60 mm ahead: the lumen nearly closes
    if (p.z() > 80 && p.z() < 100) p.head<2>() *= 0.02f;
  r.UpdateVertices(v);
  Image squeezed = r.Render(pose);
  EXPECT_GT(MeanAbsDiff(rest, squeezed), 5.0);
  EXPECT_GT(MeanGrey(squeezed, 63.5, 63.5, 6), MeanGrey(rest, 63.5, 63.5, 6) + 20);
  r.UpdateVertices(tube.mesh.vertices_mm);
  EXPECT_EQ(r.Render(pose).rgb, rest.rgb);
  EXPECT_THROW(r.UpdateVertices(std::vector<Eigen::Vector3f>(3)), Error);
}

// wall wholly outside the view's cone or past the far plane cannot show:
// skipping it leaves the image as it is and draws far fewer triangles
TEST(Renderer, WallThatCannotShowIsNotDrawn) {
  Tube tube = MakeTube(1200, 25, 600, 0.2);
  CameraConfig far_off;
  far_off.far_mm = 1e5;
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  Renderer all(tube.mesh, tube.vertex_arc_mm, 128, 128, far_off);
  const int n_triangles = static_cast<int>(tube.mesh.triangles.size());
  for (const geometry::Pose& pose :
       {AxisPose(tube, 300), LookAlong(tube.Point(300), -tube.Tangent(300), Eigen::Vector3d(0, 1, 0))}) {
    const Image culled = r.Render(pose);
    EXPECT_LT(r.last_triangles_drawn(), n_triangles / 3);  // 300 of the 1200 mm, the way it looks
    EXPECT_LT(MeanAbsDiff(all.Render(pose), culled), 1.0);
    EXPECT_GT(MeanGrey(culled, 63.5, 63.5, 60), 10.0);
  }
  all.Render(AxisPose(tube, 300));
  EXPECT_LT(all.last_triangles_drawn(), 0.8 * n_triangles);  // the 300 mm behind the lens left out
}

// the arcs only order the triangles: where loops of a CT colon touch or a
// pouch folds back, wall whose arc lies far from the camera's is still drawn
// (left out, the empty background would read as a lumen)
TEST(Renderer, WallIsDrawnWhateverItsArc) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  std::vector<float> arcs = tube.vertex_arc_mm;
  for (size_t v = 0; v < arcs.size(); ++v)
    if (tube.mesh.vertices_mm[v].z() > 150) arcs[v] += 1000;  // as if it bounded a loop 1 m on
  Renderer as_is(tube.mesh, tube.vertex_arc_mm, 64, 64, CameraConfig());
  Renderer relabelled(tube.mesh, arcs, 64, 64, CameraConfig());
  for (const geometry::Pose& pose :
       {LookAlong(Eigen::Vector3d(13, 0, 160), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)),
        AxisPose(tube, 100)}) {
    const Image expected = as_is.Render(pose);
    const Image& im = relabelled.Render(pose);
    EXPECT_GT(MeanGrey(im, 31.5, 31.5, 10), 0.9 * MeanGrey(expected, 31.5, 31.5, 10));
    EXPECT_LT(MeanAbsDiff(im, expected), 1.0);
  }
}

TEST(Renderer, WindingIsDetectedEitherWay) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Tube flipped = tube;
  for (auto& t : flipped.mesh.triangles) std::swap(t[1], t[2]);
  Renderer a(tube.mesh, tube.vertex_arc_mm, 64, 64, CameraConfig());
  Renderer b(flipped.mesh, flipped.vertex_arc_mm, 64, 64, CameraConfig());
  Renderer c(tube.mesh, {}, 64, 64, CameraConfig());  // no arcs: signed volume, draws all
  Image ia = a.Render(AxisPose(tube, 60));
  Image ib = b.Render(AxisPose(tube, 60));
  Image ic = c.Render(AxisPose(tube, 60));
  EXPECT_LT(MeanAbsDiff(ia, ib), 0.5);
  EXPECT_LT(MeanAbsDiff(ia, ic), 1.0);
  EXPECT_LT(DarkestSpot(ib).x(), 40);
}

TEST(Renderer, TwoRenderersOnTwoThreadsMatchOne) {
  Tube tube = MakeTube(600, 25, 400, 0.2);
  std::vector<geometry::Pose> poses;
  for (int i = 0; i < 6; ++i) poses.push_back(AxisPose(tube, 50 + 40 * i));
  std::vector<Image> reference;
  {
    Renderer one(tube.mesh, tube.vertex_arc_mm, 96, 96, CameraConfig());
    for (int i = 0; i < 6; ++i) reference.push_back(one.Render(poses[i]));
  }
  // constructed here, rendered there (the env builds renderers, then threads use them)
  Renderer r1(tube.mesh, tube.vertex_arc_mm, 96, 96, CameraConfig());
  Renderer r2(tube.mesh, tube.vertex_arc_mm, 96, 96, CameraConfig());
  std::vector<Image> out1, out2;
  auto run = [&](Renderer* r, std::vector<Image>* out) {
    for (int rep = 0; rep < 5; ++rep)
      for (int i = 0; i < 6; ++i) {
        const Image& im = r->Render(poses[i]);
        if (rep == 4) out->push_back(im);
      }
  };
  std::thread t1(run, &r1, &out1), t2(run, &r2, &out2);
  t1.join();
  t2.join();
  ASSERT_EQ(out1.size(), 6u);
  ASSERT_EQ(out2.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(out1[i].rgb, reference[i].rgb) << i;
    EXPECT_EQ(out2[i].rgb, reference[i].rgb) << i;
  }
}

TEST(Renderer, LookMatchesTheReferenceShader) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  // down the lumen, and obliquely at the near wall (vessels, mottle,
  // highlight and the highlight knee)
  const geometry::Pose views[2] = {
      AxisPose(tube, 60),
      LookAlong(Eigen::Vector3d(10, 0, 100), Eigen::Vector3d(1, 0.3, 0.4).normalized(),
                Eigen::Vector3d(0, 1, 0))};
  for (int v = 0; v < 2; ++v) {
    const Image& im = r.Render(views[v]);
    double sum = 0, worst = 0;
    for (int b = 0; b < 256; ++b) {
      double s = 0;
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) s += Grey(im, (b % 16) * 8 + x, (b / 16) * 8 + y);
      const double d = std::abs(s / 64 - kReferenceBlocks[v][b]);
      sum += d;
      worst = std::max(worst, d);
    }
    // measured: mean 0.06, worst 1 (the reference is rounded to integers);
    // another noise pattern or a lost term moves blocks by several levels
    EXPECT_LT(sum / 256, 0.3) << "view " << v;
    EXPECT_LT(worst, 2.0) << "view " << v;
  }
}

// 10 mm off the axis of the inline tube, looking at its wall
geometry::Pose FacingTheWall() {
  return LookAlong(Eigen::Vector3d(10, 0, 100), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
}

TEST(Renderer, EachRendererCompilesItsOwnConfig) {
  // the camera config is compiled into the shaders: renderers with
  // different configs in one process must each keep their own
  Tube tube = MakeTube(400, 25, 0, 0.2);
  CameraConfig plain, bright;
  plain.vessel_strength = 0;
  plain.mottle_strength = 0;
  bright.light_gain = 2.0;
  Renderer a(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  Renderer b(tube.mesh, tube.vertex_arc_mm, 128, 128, plain);
  Renderer c(tube.mesh, tube.vertex_arc_mm, 128, 128, bright);
  const geometry::Pose wall = FacingTheWall();
  Image ia = a.Render(wall), ib = b.Render(wall), ic = c.Render(wall);
  // no vessels, no mottle: another image of the same wall
  EXPECT_GT(MeanAbsDiff(ia, ib), 2.0);
  EXPECT_GT(MeanGrey(ic, 63.5, 63.5, 40), MeanGrey(ia, 63.5, 63.5, 40) + 10);
  EXPECT_EQ(a.Render(wall).rgb, ia.rgb);  // rendering b and c left a alone
}

TEST(Renderer, SetConfigChangesTheLookAndBackRestoresIt) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  const geometry::Pose wall = FacingTheWall();
  const Image plain = r.Render(wall);
  CameraConfig bright;
  bright.light_gain = 2.0;
  r.SetConfig(bright, 0);
  EXPECT_GT(MeanGrey(r.Render(wall), 63.5, 63.5, 40), MeanGrey(plain, 63.5, 63.5, 40) + 10);
  r.SetConfig(CameraConfig(), 0);
  EXPECT_EQ(r.Render(wall).rgb, plain.rgb);
}

// per-pixel grey variance around the 5x5 mean: the image's fine detail
double FineVariance(const Image& im) {
  double s = 0;
  int n = 0;
  for (int y = 2; y < im.height - 2; ++y)
    for (int x = 2; x < im.width - 2; ++x) {
      double m = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) m += Grey(im, x + dx, y + dy) / 25.0;
      s += (Grey(im, x, y) - m) * (Grey(im, x, y) - m), ++n;
    }
  return s / n;
}

TEST(Renderer, SensorGainBlurAndNoiseDoWhatTheySay) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  const geometry::Pose wall = FacingTheWall();
  const Image plain = r.Render(wall);
  CameraConfig c;
  c.sensor_gain = 0.5;  // halves every level (rounded)
  r.SetConfig(c, 0);
  const Image half = r.Render(wall);
  for (size_t i = 0; i < plain.rgb.size(); i += 97) EXPECT_NEAR(half.rgb[i], 0.5 * plain.rgb[i], 0.51);
  c = CameraConfig();
  c.blur_deg = 1.5;  // ~2 px at 128 px over 90.5 deg: the fine detail goes
  r.SetConfig(c, 0);
  EXPECT_LT(FineVariance(r.Render(wall)), 0.5 * FineVariance(plain));
  c = CameraConfig();
  c.noise_levels = 8;
  r.SetConfig(c, 7);
  const Image noisy = r.Render(wall);
  double s = 0, s2 = 0;
  int n = 0;
  for (size_t i = 0; i < plain.rgb.size(); ++i) {
    if (plain.rgb[i] < 30 || plain.rgb[i] > 225) continue;  // no clipping
    const double d = double(noisy.rgb[i]) - plain.rgb[i];
    s += d, s2 += d * d, ++n;
  }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(s / n, 0.0, 0.5);
  EXPECT_NEAR(std::sqrt(s2 / n), 8.0, 0.8);
  // the same seed, the same noise; another seed, other noise
  r.SetConfig(c, 7);
  EXPECT_EQ(r.Render(wall).rgb, noisy.rgb);
  r.SetConfig(c, 8);
  EXPECT_NE(r.Render(wall).rgb, noisy.rgb);
}

// the level the brightest 5% of the view's disc reach, brightest channel
int TopLevel(const Image& im) {
  std::vector<int> v;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const double dx = x + 0.5 - 0.5 * im.width, dy = y + 0.5 - 0.5 * im.height;
      if (dx * dx + dy * dy > 0.25 * im.width * im.width) continue;
      const uint8_t* p = im.Pixel(x, y);
      v.push_back(std::max({p[0], p[1], p[2]}));
    }
  std::sort(v.begin(), v.end());
  return v[v.size() * 95 / 100];
}

// the share of the view's disc whose brightest channel is at least `level`
double ShareAtLeast(const Image& im, int level) {
  int n = 0, at = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const double dx = x + 0.5 - 0.5 * im.width, dy = y + 0.5 - 0.5 * im.height;
      if (dx * dx + dy * dy > 0.25 * im.width * im.width) continue;
      const uint8_t* p = im.Pixel(x, y);
      ++n, at += std::max({p[0], p[1], p[2]}) >= level;
    }
  return double(at) / n;
}

TEST(Renderer, AutoLightDimsAtTheWallAndLeavesTheLumenLit) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  CameraConfig c;
  c.auto_light_level = 0.8;
  Renderer r(tube.mesh, tube.vertex_arc_mm, 128, 128, c);
  // 3 mm from the wall, facing it half down the tube: at full light, the
  // first frame is white
  const geometry::Pose pressed = LookAlong(Eigen::Vector3d(22, 0, 100), Eigen::Vector3d(1, 0, 1).normalized(),
                                           Eigen::Vector3d(0, 1, 0));
  const Image white = r.Render(pressed);
  Image dimmed;
  for (int k = 0; k < 15; ++k) dimmed = r.Render(pressed);
  double dark = 0;
  const Eigen::Vector2d spot = DarkestSpot(dimmed, &dark);
  EXPECT_GT(ShareAtLeast(white, 250), 0.9);
  EXPECT_LT(r.auto_light(), 0.05);
  // dimmed, the view holds its level (to a frame's lag) and shows the way on:
  // the darkest spot, the tube ahead, at the side it turns to
  EXPECT_LE(TopLevel(dimmed), 0.8 * 255 + 15);
  EXPECT_LT(ShareAtLeast(dimmed, 250), 0.02);
  EXPECT_GT((spot - Eigen::Vector2d(63.5, 63.5)).norm(), 40.0) << spot.transpose();
  EXPECT_LT(dark, 60);
  // a new episode starts at full light
  r.SetConfig(c, 0);
  EXPECT_EQ(r.auto_light(), 1.0);
  EXPECT_EQ(r.Render(pressed).rgb, white.rgb);
  // down the lumen it stays at full light: the same frames as without it
  Renderer off(tube.mesh, tube.vertex_arc_mm, 128, 128, CameraConfig());
  const Image axis = off.Render(AxisPose(tube, 60));
  r.SetConfig(c, 0);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(r.Render(AxisPose(tube, 60)).rgb, axis.rgb) << "frame " << k;
  EXPECT_EQ(r.auto_light(), 1.0);
}

TEST(Renderer, Size1024Works) {
  Tube tube = MakeTube(400, 25, 0, 0.2);
  Renderer r(tube.mesh, tube.vertex_arc_mm, 1024, 1024, CameraConfig());
  const Image& im = r.Render(AxisPose(tube, 60));
  ASSERT_EQ(im.rgb.size(), 1024u * 1024 * 3);
  EXPECT_LT((DarkestSpot(im) - Eigen::Vector2d(511.5, 511.5)).norm(), 64.0);
  EXPECT_THROW(Renderer(tube.mesh, tube.vertex_arc_mm, 4, 4, CameraConfig()), Error);
}

TEST(View, ProjectionPutsTheAxisAtTheCentreAndFollowsTheFieldOfView) {
  CameraConfig c;
  const geometry::Pose pose = LookAlong(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, 1),
                                        Eigen::Vector3d(0, 1, 0));
  Eigen::Vector2d px;
  ASSERT_TRUE(ProjectPoint(c, 128, 128, pose, Eigen::Vector3d(1, 2, 103), &px));
  EXPECT_NEAR(px.x(), 63.5, 1e-9);
  EXPECT_NEAR(px.y(), 63.5, 1e-9);
  // a point at half the field of view to the right lands on the right edge
  const double tan_half = std::tan(0.5 * c.fov_deg * M_PI / 180);
  ASSERT_TRUE(ProjectPoint(c, 128, 128, pose, Eigen::Vector3d(1 + 100 * tan_half, 2, 103), &px));
  EXPECT_NEAR(px.x(), 127.5, 1e-6);
  // body +y is image down
  ASSERT_TRUE(ProjectPoint(c, 128, 128, pose, Eigen::Vector3d(1, 12, 103), &px));
  EXPECT_GT(px.y(), 63.5);
  EXPECT_FALSE(ProjectPoint(c, 128, 128, pose, Eigen::Vector3d(1, 2, 0), &px));
  EXPECT_NEAR(pose.Forward().z(), 1, 1e-12);
  EXPECT_NEAR(pose.Down().y(), 1, 1e-12);
}

TEST(CameraConfig, ShippedFileReadsCompletelyAndBadValuesThrow) {
  Config cfg = Config::LoadFile(std::string(COLONSIM_ROOT) + "/configs/camera.yaml");
  CameraConfig c = FromConfig(cfg);
  EXPECT_NO_THROW(cfg.CheckAllUsed());
  EXPECT_DOUBLE_EQ(c.fov_deg, 90.5);
  EXPECT_THROW(FromConfig(Config::LoadString("fov_deg: 200", "t")), Error);
  EXPECT_THROW(FromConfig(Config::LoadString("near_mm: 5\nfar_mm: 4", "t")), Error);
}

}  // namespace
}  // namespace colonsim::render
