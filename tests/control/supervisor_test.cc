// The supervision protocol on C0 with scripted lumen-loss sequences: when the
// controller asks (rule-based after 1 lost step, DVC after 50), when the user
// overrides (reversal, after its reaction delay), when it hands back, the
// counts, and that a supervised baseline gets through.
#include "colonsim/control/supervisor.h"

#include <gtest/gtest.h>

#include "colonsim/control/controller.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/render/view.h"

namespace colonsim::control {
namespace {

using Insertion = env::Action::Insertion;

std::shared_ptr<const geometry::ColonModel> C0() {
  static auto m = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  return m;
}

bool Same(const env::Action& a, const env::Action& b) {
  return a.pitch == b.pitch && a.yaw == b.yaw && a.roll == b.roll && a.insertion == b.insertion;
}

SupervisionConfig Instant() {
  SupervisionConfig c;
  c.reaction_delay_s = 0;
  return c;
}

// the tip in the straight descending colon, looking down the lumen (seen) or
// at its side wall with the capsule's body across the lumen, touching
// nothing (lost); one still step so the env detects
void Show(env::ColonEnv& env, bool lumen) {
  const auto& cl = C0()->centerline;
  if (lumen) {
    env.PlaceTip(render::CenterlineView(cl, 450));
  } else {
    const Eigen::Vector3d across = cl.TangentAt(450).unitOrthogonal();
    geometry::Pose side;
    side.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), across);
    side.position_mm = cl.PointAt(450) + 17 * across;
    env.PlaceTip(side);
  }
  env::Action hold;
  hold.insertion = Insertion::kHold;
  env.Step(hold);
  ASSERT_EQ(env.info().lumen.detected, lumen);
}

// plays `script` ('+' lumen seen, '-' lost) through the supervisor; returns
// the mode after each step as a string (a autonomous, o override, d demanded)
std::string Play(env::ColonEnv& env, Supervisor& sup, const std::string& script) {
  std::string modes;
  const env::Action mine{0, 1, 0};
  for (char c : script) {
    Show(env, c == '+');
    const env::Action out = sup.Filter(env, mine);
    modes += "aod"[static_cast<int>(sup.mode())];
    if (sup.mode() == Supervisor::Mode::kAutonomous) {
      EXPECT_TRUE(Same(out, mine));
    }
  }
  return modes;
}

TEST(SupervisorTest, RuleBasedAsksAfterOneLostStep) {
  const SupervisionConfig cfg = Instant();
  ASSERT_EQ(SearchSteps(cfg, "rule-based"), 0);
  env::ColonEnv env(C0(), env::EnvConfig{});
  env.Reset(1);
  SimulatedUser user(cfg, env.config().dt_s());
  Supervisor sup(&user, SearchSteps(cfg, "rule-based"));
  sup.Reset(1);
  EXPECT_EQ(Play(env, sup, "++-"), "aad");
  EXPECT_EQ(sup.demands(), 1);
  // help once per loss, not once per step; the user hands back once the lumen
  // is centred, and the next loss asks again
  EXPECT_EQ(Play(env, sup, "--++-"), "ddaad");
  EXPECT_EQ(sup.demands(), 2);
  EXPECT_EQ(sup.overrides(), 0);
}

TEST(SupervisorTest, DvcSearchesFiftyStepsBeforeItAsks) {
  const SupervisionConfig cfg = Instant();
  ASSERT_EQ(SearchSteps(cfg, "policy:assets/policies/dvc_c0.ckpt"), 50);
  env::ColonEnv env(C0(), env::EnvConfig{});
  env.Reset(2);
  SimulatedUser user(cfg, env.config().dt_s());
  Supervisor sup(&user, 50);
  sup.Reset(2);
  // 50 lost steps are the controller's to search; a lumen seen in between
  // restarts its count; the 51st lost step in a row asks the user
  EXPECT_EQ(Play(env, sup, std::string(50, '-') + "+" + std::string(50, '-')), std::string(101, 'a'));
  EXPECT_EQ(sup.demands(), 0);
  EXPECT_EQ(Play(env, sup, "-"), "d");
  EXPECT_EQ(sup.demands(), 1);
  // while it drives (no reaction delay here) the user inserts by hand
  EXPECT_EQ(sup.Filter(env, env::Action{}).insertion, Insertion::kPush);
}

TEST(SupervisorTest, OverridesAReversalAfterItsReactionDelay) {
  const auto& cl = C0()->centerline;
  SupervisionConfig cfg;
  cfg.reaction_delay_s = 0.3;  // 9 steps at 30 Hz
  env::ColonEnv env(C0(), env::EnvConfig{});
  env.Reset(2);
  SimulatedUser user(cfg, env.config().dt_s());
  Supervisor sup(&user, 50);
  sup.Reset(2);
  env.PlaceTip(render::CenterlineView(cl, 450));  // the straight descending colon
  env.Step(env::Action{});
  EXPECT_EQ(sup.Filter(env, env::Action{}).insertion, Insertion::kAuto);
  // held 30 mm behind the furthest point reached (unsafe): the step, from 0,
  // on which the user takes over; it notices after 9 steps, on the 10th
  auto reverse = [&] {
    for (int k = 0; k < 20; ++k) {
      env.PlaceTip(render::CenterlineView(cl, 420));
      env.Step(env::Action{});
      sup.Filter(env, env::Action{});
      if (sup.mode() == Supervisor::Mode::kOverride) return k;
    }
    return -1;
  };
  EXPECT_EQ(reverse(), 9);
  EXPECT_EQ(sup.overrides(), 1);
  // and it reacts as late once in control: held still, then pushing
  for (int k = 0; k < 8; ++k) EXPECT_EQ(sup.Filter(env, env::Action{}).insertion, Insertion::kHold) << k;
  EXPECT_EQ(sup.Filter(env, env::Action{}).insertion, Insertion::kPush);
  // back at the furthest point, looking down the lumen: control returns
  env.PlaceTip(render::CenterlineView(cl, 453));
  env.Step(env::Action{});
  ASSERT_TRUE(env.info().lumen.detected);
  ASSERT_LE(env.info().lumen.ld, cfg.handback_ld);
  const env::Action mine{0, 1, 0};
  EXPECT_TRUE(Same(sup.Filter(env, mine), mine));
  EXPECT_EQ(sup.mode(), Supervisor::Mode::kAutonomous);
  EXPECT_EQ(sup.overrides(), 1);
  // unsafe again straight after the hand-back: the user notices as late as
  // the first time, not at once (its count starts over when it takes control)
  EXPECT_EQ(reverse(), 9);
  EXPECT_EQ(sup.overrides(), 2);
}

TEST(SupervisorTest, AnUnskilledUserSteersAtRandomButReproducibly) {
  const auto& cl = C0()->centerline;
  env::ColonEnv env(C0(), env::EnvConfig{});
  env.Reset(4);
  // the tip turned 30 degrees off the centreline: a skilled user always
  // steers back the same way; one of skill 0 anyhow, the same for a seed
  geometry::Pose off = render::CenterlineView(cl, 450);
  off.orientation = off.orientation * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY());
  env.PlaceTip(off);
  env.Step(env::Action{});
  auto commands = [&](double skill, uint64_t seed) {
    SupervisionConfig cfg = Instant();
    cfg.skill = skill;
    SimulatedUser user(cfg, env.config().dt_s());
    user.Reset(seed);
    user.TakeOver();
    std::vector<int> yaw;
    for (int k = 0; k < 300; ++k) yaw.push_back(static_cast<int>(user.Steer(env).yaw));
    return yaw;
  };
  const auto skilled = commands(1.0, 7);
  for (int y : skilled) ASSERT_EQ(y, skilled[0]);
  ASSERT_NE(skilled[0], 0);
  const auto random = commands(0.0, 7);
  int off_course = 0;
  for (size_t k = 0; k < random.size(); ++k) off_course += random[k] != skilled[k];
  EXPECT_NEAR(off_course / 300.0, 2.0 / 3.0, 0.1);  // uniform over {-1, 0, 1}
  EXPECT_EQ(commands(0.0, 7), random);
  EXPECT_NE(commands(0.0, 8), random);
}

TEST(SupervisorTest, SupervisedBaselineReachesTheCaecumOfC0) {
  // unsupervised, the rule-based controller stops where it loses the lumen;
  // with the user taking over there it gets through
  env::ColonEnv env(C0(), env::EnvConfig{});
  RuleBasedController rb(RuleBasedConfig{});
  SimulatedUser user(SupervisionConfig{}, env.config().dt_s());
  Supervisor sup(&user, 0);
  env.Reset(3);
  sup.Reset(3);
  env::StepResult r;
  while (!r.done) r = env.Step(sup.Filter(env, rb.Act(env.observation(), env.info().lumen)));
  EXPECT_EQ(r.end, env::EndReason::kCaecum);
  EXPECT_GE(sup.demands(), 1);
  EXPECT_LT(env.info().step, 6000);
}

}  // namespace
}  // namespace colonsim::control
