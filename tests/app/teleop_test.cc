// The person as the supervision protocol's user: keys steer, latch for a
// moment, toggle insertion, and one key takes control (an override) and
// gives it back. The window itself is tested under Xvfb (teleop_xvfb_test.sh).
#include "colonsim/app/teleop.h"

#include <gtest/gtest.h>

#include "colonsim/geometry/generator.h"
#include "colonsim/render/view.h"

namespace colonsim::app {
namespace {

using Insertion = env::Action::Insertion;
constexpr int kLeft = 65361, kDown = 65364;

TEST(HumanUserTest, KeysSteerForAMomentAndToggleInsertion) {
  HumanUser user;
  const auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  env::ColonEnv env(model, env::EnvConfig{});
  env.Reset(1);
  EXPECT_FALSE(user.OnKey('x'));  // not the user's key
  ASSERT_TRUE(user.OnKey(kLeft));
  ASSERT_TRUE(user.OnKey(kDown));
  ASSERT_TRUE(user.OnKey('d'));
  env::Action a = user.Steer(env);
  EXPECT_EQ(a.yaw, -1);
  EXPECT_EQ(a.pitch, 1);
  EXPECT_EQ(a.roll, 1);
  EXPECT_EQ(a.insertion, Insertion::kHold);  // no push until w
  for (int k = 0; k < 10; ++k) a = user.Steer(env);
  EXPECT_EQ(a.yaw, 0);  // the press has worn off
  user.OnKey('w');
  EXPECT_EQ(user.Steer(env).insertion, Insertion::kPush);
  user.OnKey('w');
  EXPECT_EQ(user.Steer(env).insertion, Insertion::kHold);
  // a joystick deflected past half way steers while held
  user.OnJoystick(0.9, -0.2, 0, false, false);
  EXPECT_EQ(user.Steer(env).yaw, 1);
  EXPECT_EQ(user.Steer(env).pitch, 0);
}

TEST(HumanUserTest, SpaceTakesControlAsAnOverrideAndGivesItBack) {
  const auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  env::ColonEnv env(model, env::EnvConfig{});
  env.Reset(1);
  env.PlaceTip(render::CenterlineView(model->centerline, 450));
  env.Step(env::Action{});
  ASSERT_TRUE(env.info().lumen.detected);
  HumanUser user;
  control::Supervisor sup(&user, 50);
  sup.Reset(1);
  const env::Action mine{0, 1, 0};
  EXPECT_EQ(sup.Filter(env, mine).yaw, 1);  // the controller drives
  user.OnKey(' ');
  user.OnKey(kLeft);
  const env::Action a = sup.Filter(env, mine);
  EXPECT_EQ(sup.mode(), control::Supervisor::Mode::kOverride);
  EXPECT_TRUE(user.in_control());
  EXPECT_EQ(a.yaw, -1);  // the person's command, not the controller's
  EXPECT_EQ(sup.Filter(env, mine).insertion, Insertion::kHold);
  EXPECT_EQ(sup.mode(), control::Supervisor::Mode::kOverride);  // stays until given back
  user.OnKey(' ');
  EXPECT_EQ(sup.Filter(env, mine).yaw, 1);
  EXPECT_EQ(sup.mode(), control::Supervisor::Mode::kAutonomous);
  EXPECT_FALSE(user.in_control());
  EXPECT_EQ(sup.overrides(), 1);
  EXPECT_EQ(sup.demands(), 0);
}

}  // namespace
}  // namespace colonsim::app
