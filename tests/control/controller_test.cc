#include "colonsim/control/controller.h"

#include <gtest/gtest.h>

#include "colonsim/geometry/generator.h"

namespace colonsim::control {
namespace {

Image Blank(int size) {
  Image img;
  img.Resize(size, size);
  return img;
}

vision::Lumen At(double x, double y) {
  vision::Lumen l;
  l.detected = true;
  l.center_px = {x, y};
  return l;
}

TEST(RuleBasedTest, TurnsTowardsTheLumen) {
  RuleBasedController c(RuleBasedConfig{});
  const Image img = Blank(128);
  // image centre is 63.5; right of it -> yaw +1, below it -> pitch +1
  env::Action a = c.Act(img, At(110, 63.5));
  EXPECT_EQ(a.yaw, 1.0);
  EXPECT_EQ(a.pitch, 0.0);
  a = c.Act(img, At(63.5, 10));
  EXPECT_EQ(a.pitch, -1.0);
  EXPECT_EQ(a.yaw, 0.0);
  // within half a step of beta: no turn
  a = c.Act(img, At(66, 61));
  EXPECT_EQ(a.yaw, 0.0);
  EXPECT_EQ(a.pitch, 0.0);
  // no lumen, no signal
  a = c.Act(img, vision::Lumen{});
  EXPECT_EQ(a.yaw, 0.0);
  EXPECT_EQ(a.pitch, 0.0);
  EXPECT_EQ(a.roll, 0.0);
}

TEST(RuleBasedTest, ContinuousIsProportional) {
  RuleBasedConfig cfg;
  cfg.continuous = true;
  cfg.beta_per_px = 0.02;
  RuleBasedController c(cfg);
  const env::Action a = c.Act(Blank(128), At(63.5 + 10, 63.5 - 20));
  EXPECT_NEAR(a.yaw, 0.2, 1e-12);
  EXPECT_NEAR(a.pitch, -0.4, 1e-12);
  // the error is measured at 128 px whatever the frame size
  const env::Action b = c.Act(Blank(256), At(127.5 + 20, 127.5));
  EXPECT_NEAR(b.yaw, 0.2, 1e-12);
}

TEST(RuleBasedTest, AdvancesAlongTheRectumOfC0) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  env::ColonEnv e(model, env::EnvConfig{});
  e.Reset(5);
  RuleBasedController c(RuleBasedConfig{});
  const double start = e.info().arc_mm;
  for (int k = 0; k < 300; ++k) e.Step(c.Act(e.observation(), e.info().lumen));
  // 10 s at up to 10 mm/s
  EXPECT_GT(e.info().arc_mm - start, 30.0);  // of at most 100 mm (10 s at 10 mm/s)
}

TEST(RandomTest, SeededAndCoversTheActions) {
  RandomController a, b;
  a.Reset(9);
  b.Reset(9);
  int seen[3] = {0, 0, 0};
  for (int k = 0; k < 300; ++k) {
    const env::Action x = a.Act(Blank(8), vision::Lumen{}), y = b.Act(Blank(8), vision::Lumen{});
    ASSERT_EQ(x.pitch, y.pitch);
    ASSERT_EQ(x.roll, y.roll);
    ++seen[static_cast<int>(x.yaw) + 1];
  }
  for (int n : seen) EXPECT_GT(n, 60);
}

}  // namespace
}  // namespace colonsim::control
