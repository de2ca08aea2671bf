#include "colonsim/env/colon_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "colonsim/common/config.h"
#include "colonsim/env/env_config.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/io.h"
#include "colonsim/render/view.h"

namespace colonsim::env {
namespace {

std::shared_ptr<const geometry::ColonModel> C0() {
  static auto m = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  return m;
}

vision::Lumen Seen(double ld) {
  vision::Lumen l;
  l.detected = true;
  l.ld = ld;
  return l;
}

TEST(ColonEnvTest, RewardFollowsTheEquationCaseByCase) {
  EnvConfig c;
  ColonEnv env(C0(), c);
  // C (1 - |P_L - P_c| / D_max), D_max = 64 px at 128: ld is distance / 64
  EXPECT_DOUBLE_EQ(env.CentringReward(Seen(0.0)), 1.0);
  EXPECT_DOUBLE_EQ(env.CentringReward(Seen(0.25)), 0.75);
  EXPECT_DOUBLE_EQ(env.CentringReward(Seen(1.0)), 0.0);
  EXPECT_DOUBLE_EQ(env.CentringReward(vision::Lumen{}), -1.0);
  // the authors' variant: C = 3, -3 when lost
  c.reward.centring_scale = 3;
  c.reward.lost_reward = -3;
  ColonEnv authors(C0(), c);
  EXPECT_DOUBLE_EQ(authors.CentringReward(Seen(0.5)), 1.5);
  EXPECT_DOUBLE_EQ(authors.CentringReward(vision::Lumen{}), -3.0);
}

TEST(ColonEnvTest, ProgressRewardPaysNewGroundOnly) {
  EnvConfig c;
  c.reward.progress_reward_per_mm = 0.5;
  ColonEnv env(C0(), c);
  env.Reset(4);
  const double len = C0()->centerline.length_mm();
  // driving in: the reward beyond the centring term sums to 0.5 per mm of
  // centreline newly reached
  const double start = env.info().max_progress * len;
  double extra = 0;
  for (int k = 0; k < 45; ++k) {
    const StepResult r = env.Step(Action{});
    extra += r.reward - env.CentringReward(env.info().lumen);
  }
  const double reached = env.info().max_progress * len;
  EXPECT_GT(reached - start, 10.0);
  EXPECT_NEAR(extra, 0.5 * (reached - start), 1e-9);
  // back over ground already reached: nothing beyond the centring term
  env.PlaceTip(render::CenterlineView(C0()->centerline, env.info().arc_mm - 8));
  const StepResult back = env.Step(Action{});
  EXPECT_NEAR(back.reward, env.CentringReward(env.info().lumen), 1e-9);
}

TEST(ColonEnvTest, RandomStartsSpreadAlongTheColonAndReversalEnds) {
  EnvConfig c;
  c.random_start_fraction = 0.8;
  c.reversal_end_mm = 30;
  ColonEnv env(C0(), c);
  const auto& cl = C0()->centerline;
  double lo = 1e9, hi = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    env.Reset(seed);
    lo = std::min(lo, env.info().arc_mm);
    hi = std::max(hi, env.info().arc_mm);
  }
  EXPECT_LT(lo, 0.25 * cl.length_mm());
  EXPECT_GT(hi, 0.6 * cl.length_mm());
  EXPECT_LT(hi, 0.8 * cl.length_mm() + 5);
  // 30 mm behind the furthest arc reached ends the episode as back at the start
  env.Reset(3);
  const double start = env.info().arc_mm;
  env.PlaceTip(render::CenterlineView(cl, start - 20));
  EXPECT_FALSE(env.Step(Action{}).done);
  env.PlaceTip(render::CenterlineView(cl, start - 40));
  const StepResult r = env.Step(Action{});
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.end, EndReason::kBackAtStart);
}

TEST(ColonEnvTest, TipAtTheCaecumEndsWithTheBonus) {
  ColonEnv env(C0(), EnvConfig{});
  env.Reset(1);
  const auto& cl = C0()->centerline;
  env.PlaceTip(render::CenterlineView(cl, cl.length_mm() - 10));
  const StepResult r = env.Step(Action{});
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.end, EndReason::kCaecum);
  EXPECT_GE(r.reward, 10.0 - 1.0);  // +10 plus the step's centring reward in [-1, 1]
  EXPECT_LE(r.reward, 10.0 + 1.0);
  EXPECT_TRUE(env.IsDone());
}

TEST(ColonEnvTest, BackAtTheStartAfterMovingEndsWithThePenalty) {
  ColonEnv env(C0(), EnvConfig{});
  env.Reset(2);
  const auto& cl = C0()->centerline;
  // no penalty at the start itself: the tip has not moved yet
  EXPECT_FALSE(env.Step(Action{}).done);
  env.PlaceTip(render::CenterlineView(cl, 150));
  EXPECT_FALSE(env.Step(Action{}).done);
  env.PlaceTip(render::CenterlineView(cl, 20));
  const StepResult r = env.Step(Action{});
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.end, EndReason::kBackAtStart);
  EXPECT_LE(r.reward, -10.0 + 1.0);
}

TEST(ColonEnvTest, InsertsOnlyWhileTheLumenIsSeen) {
  ColonEnv env(C0(), EnvConfig{});
  env.Reset(3);
  ASSERT_TRUE(env.info().lumen.detected) << "the start looks down the rectum";
  env.Step(Action{});
  EXPECT_DOUBLE_EQ(env.info().insertion_mm_s, 10.0);
  // turn hard into the wall until the lumen is lost; then insertion stops
  for (int k = 0; k < 200 && env.info().lumen.detected; ++k) env.Step(Action{1, 0, 0});
  ASSERT_FALSE(env.info().lumen.detected);
  env.Step(Action{1, 0, 0});
  EXPECT_DOUBLE_EQ(env.info().insertion_mm_s, 0.0);
}

// the automatic light control dims the tip light as the tip turns into the
// wall and pushes on it; each episode starts at full light; off, it stays full
TEST(ColonEnvTest, AutomaticLightDimsAtTheWall) {
  EnvConfig c;
  c.insertion_needs_lumen = false;
  c.camera.auto_light_level = 0.8;
  ColonEnv env(C0(), c), plain(C0(), EnvConfig{});
  env.Reset(3);
  plain.Reset(3);
  EXPECT_EQ(env.info().light, 1.0);
  double dimmest = 1.0;
  for (int k = 0; k < 150; ++k) {
    env.Step(Action{1, 0, 0});
    plain.Step(Action{1, 0, 0});
    dimmest = std::min(dimmest, env.info().light);
    ASSERT_EQ(plain.info().light, 1.0) << "step " << k;
  }
  EXPECT_LT(dimmest, 0.3);
  env.Reset(4);
  EXPECT_EQ(env.info().light, 1.0);
}

TEST(ColonEnvTest, SameSeedSameEpisodeBitwise) {
  ColonEnv a(C0(), EnvConfig{}), b(C0(), EnvConfig{});
  a.Reset(42);
  b.Reset(42);
  for (int k = 0; k < 60; ++k) {
    const Action act{double(k % 3 - 1), double((k / 3) % 3 - 1), 0};
    const StepResult ra = a.Step(act), rb = b.Step(act);
    ASSERT_EQ(ra.reward, rb.reward) << "step " << k;
    ASSERT_EQ(a.info().tip.position_mm, b.info().tip.position_mm);
    ASSERT_EQ(a.observation().rgb, b.observation().rgb);
  }
  // and another seed starts elsewhere
  ColonEnv c(C0(), EnvConfig{});
  c.Reset(43);
  EXPECT_NE(c.info().tip.position_mm, a.info().tip.position_mm);
}

TEST(ColonEnvTest, HorizonEndsTheEpisode) {
  EnvConfig c;
  c.horizon_steps = 5;
  ColonEnv env(C0(), c);
  env.Reset(4);
  StepResult r;
  for (int k = 0; k < 5; ++k) r = env.Step(Action{});
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.end, EndReason::kHorizon);
}

}  // namespace
}  // namespace colonsim::env

namespace colonsim::env {
namespace {

// steered at the centreline 30 mm ahead through C1's hepatic flexure (about
// 70% of the way): a displaced wall node is where the capsule pushes it, never
// a light wall corner of a pierced triangle flung across the lumen
TEST(ColonEnvTest, DrivingThroughC1FlexureKeepsTheWallOnTheCapsule) {
  const auto model = std::make_shared<const geometry::ColonModel>(geometry::LoadNamedColon("C1"));
  EnvConfig config = FromConfig(Config::LoadFile(std::string(COLONSIM_ROOT) + "/configs/env.yaml"));
  config.insertion_needs_lumen = false;
  ColonEnv env(model, config);
  env.Reset(1444542420791709261ull);
  const auto& cl = model->centerline;
  double worst_far_mm = 0;
  while (env.info().progress < 0.75) {
    const geometry::Pose tip = env.info().tip;
    const Eigen::Vector3d d = cl.PointAt(std::min(env.info().arc_mm + 30, cl.length_mm())) - tip.position_mm;
    const double ex = std::atan2(d.dot(tip.Right()), d.dot(tip.Forward()));
    const double ey = std::atan2(d.dot(tip.Down()), d.dot(tip.Forward()));
    Action a;
    a.yaw = ex > 0.05 ? 1 : ex < -0.05 ? -1 : 0;
    a.pitch = ey > 0.05 ? 1 : ey < -0.05 ? -1 : 0;
    const StepResult r = env.Step(a);
    const auto& wall = env.info().wall;
    if (wall.max_displacement_mm > 10)
      worst_far_mm = std::max(worst_far_mm, (wall.max_at_mm - env.info().tip.position_mm).norm());
    ASSERT_FALSE(r.done) << EndReasonName(r.end) << " at step " << env.info().step << ", progress "
                         << env.info().progress;
  }
  EXPECT_LT(worst_far_mm, 50);
}

}  // namespace
}  // namespace colonsim::env
