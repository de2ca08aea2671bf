// The supervision protocol on C0: when the controller asks, when the user
// overrides, when it hands back, and that a supervised baseline gets through.
#include "colonsim/control/supervisor.h"

#include <gtest/gtest.h>

#include "colonsim/control/controller.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/render/view.h"

namespace colonsim::control {
namespace {

std::shared_ptr<const geometry::ColonModel> C0() {
  static auto m = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  return m;
}

bool Same(const env::Action& a, const env::Action& b) {
  return a.pitch == b.pitch && a.yaw == b.yaw && a.roll == b.roll && a.manual_insertion == b.manual_insertion;
}

TEST(SupervisorTest, AsksAfterSearchStepsWithoutALumen) {
  env::ColonEnv env(C0(), env::EnvConfig{});
  env.Reset(1);
  Supervisor sup(SupervisionConfig{}, 5);
  sup.Reset();
  const env::Action mine{};  // holds still: the lumen stays lost
  // the lumen is seen at the start: the controller drives
  ASSERT_TRUE(env.info().lumen.detected);
  EXPECT_TRUE(Same(sup.Filter(env, mine), mine));
  // from the middle of the straight descending colon, look at its side wall
  // (no contact, so nothing is unsafe): no lumen in view
  const auto& cl = C0()->centerline;
  const Eigen::Vector3d across = cl.TangentAt(450).unitOrthogonal();
  geometry::Pose side;
  side.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), across);
  side.position_mm = cl.PointAt(450) + 17 * across;  // the capsule's body spans the lumen
  env.PlaceTip(side);
  env.Step(mine);
  sup.Reset();
  ASSERT_FALSE(env.info().lumen.detected);
  // five lost steps are the controller's to search; the sixth asks the user
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(Same(sup.Filter(env, mine), mine)) << k;
    env.Step(mine);
    ASSERT_FALSE(env.info().lumen.detected);
  }
  EXPECT_TRUE(Same(sup.Filter(env, mine), mine));
  const env::Action user = sup.Filter(env, mine);
  EXPECT_EQ(sup.mode(), Supervisor::Mode::kDemanded);
  EXPECT_EQ(sup.demands(), 1);
  EXPECT_EQ(sup.overrides(), 0);
  EXPECT_TRUE(user.manual_insertion);
  // it asks once per episode of help, not once per step
  sup.Filter(env, mine);
  EXPECT_EQ(sup.demands(), 1);
}

TEST(SupervisorTest, OverridesAReversalAndHandsBackOnTheWayIn) {
  const auto& cl = C0()->centerline;
  env::ColonEnv env(C0(), env::EnvConfig{});
  env.Reset(2);
  Supervisor sup(SupervisionConfig{}, 50);
  sup.Reset();
  env.PlaceTip(render::CenterlineView(cl, 450));  // the straight descending colon
  env.Step(env::Action{});
  EXPECT_EQ(sup.Filter(env, env::Action{}).manual_insertion, false);
  // 30 mm behind the furthest point reached: unsafe, the user takes over
  env.PlaceTip(render::CenterlineView(cl, 420));
  env.Step(env::Action{});
  const env::Action user = sup.Filter(env, env::Action{});
  EXPECT_EQ(sup.mode(), Supervisor::Mode::kOverride);
  EXPECT_EQ(sup.overrides(), 1);
  EXPECT_TRUE(user.manual_insertion);
  // back at the furthest point, looking down the lumen: control returns
  env.PlaceTip(render::CenterlineView(cl, 453));
  env.Step(env::Action{});
  ASSERT_TRUE(env.info().lumen.detected);
  ASSERT_LE(env.info().lumen.ld, SupervisionConfig{}.handback_ld);
  const env::Action mine{0, 1, 0};
  EXPECT_TRUE(Same(sup.Filter(env, mine), mine));
  EXPECT_EQ(sup.mode(), Supervisor::Mode::kAutonomous);
}

TEST(SupervisorTest, SupervisedBaselineReachesTheCaecumOfC0) {
  // unsupervised, the rule-based controller stops where it loses the lumen;
  // with the user taking over there it gets through
  env::ColonEnv env(C0(), env::EnvConfig{});
  RuleBasedController rb(RuleBasedConfig{});
  Supervisor sup(SupervisionConfig{}, 0);
  env.Reset(3);
  sup.Reset();
  env::StepResult r;
  while (!r.done) r = env.Step(sup.Filter(env, rb.Act(env.observation(), env.info().lumen)));
  EXPECT_EQ(r.end, env::EndReason::kCaecum);
  EXPECT_GE(sup.demands(), 1);
  EXPECT_LT(env.info().step, 6000);
}

}  // namespace
}  // namespace colonsim::control
