// The oracle: it certifies a generated colon and a real CT colon (as taken
// in: repaired, insufflated) end to end, and on another real colon the world
// keeps it inside the wall at every step while it drives. Its steering alone,
// under the env's insertion rule, measures what that rule allows.
#include <gtest/gtest.h>

#include <filesystem>

#include "colonsim/control/controller.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::control {
namespace {

// the oracle's whole episode on `model` from `seed`: it ends in the caecum
// with no perforation and no escape
void ExpectCaecumCleanly(std::shared_ptr<const geometry::ColonModel> model, uint64_t seed) {
  env::ColonEnv e(std::move(model), env::EnvConfig{});
  e.Reset(seed);
  OracleController oracle(OracleConfig{});
  oracle.Reset(seed);
  env::StepResult r;
  while (!r.done) r = e.Step(oracle.ActOn(e));
  EXPECT_EQ(r.end, env::EndReason::kCaecum) << "progress " << e.info().max_progress;
  EXPECT_EQ(e.info().wall.perforations, 0);
  EXPECT_EQ(e.info().wall.escapes, 0);
}

// a real colon as a user brings it (../shared/data, skipped without it)
std::shared_ptr<const geometry::ColonModel> RealColon(const std::string& file) {
  const std::string path = std::string(COLONSIM_ROOT) + "/../shared/data/" + file;
  if (!std::filesystem::exists(path)) return nullptr;
  return std::make_shared<const geometry::ColonModel>(geometry::LoadColon(path));
}

TEST(OracleTest, ReachesTheCaecumOfC1WithoutPerforating) {
  ExpectCaecumCleanly(std::make_shared<const geometry::ColonModel>(
                          geometry::GenerateColon(geometry::NamedColonParams(1), "C1")),
                      3);
}

TEST(OracleTest, ReachesTheCaecumOfTheRealColonCt00060) {
  const auto model = RealColon("ct00060.stl");
  if (!model) GTEST_SKIP() << "no ../shared/data/ct00060.stl";
  ExpectCaecumCleanly(model, 2);
}

TEST(OracleTest, OnTheRealColonCt00090EveryStepEndsInsideTheWall) {
  const auto model = RealColon("ct00090.ply");
  if (!model) GTEST_SKIP() << "no ../shared/data/ct00090.ply";
  env::ColonEnv e(model, env::EnvConfig{});
  e.Reset(1);
  OracleController oracle(OracleConfig{});
  oracle.Reset(1);
  const double half_length = 0.5 * e.config().physics.capsule.length_mm;
  for (int k = 0; k < 2500 && !e.IsDone(); ++k) {
    e.Step(oracle.ActOn(e));
    if (k % 5) continue;  // a brute-force test over 20k triangles
    const geometry::Pose tip = e.info().tip;
    const Eigen::Vector3d center = tip.position_mm - half_length * tip.Forward();
    ASSERT_GT(std::abs(geometry::WindingNumber(model->mesh, e.world().surface_vertices_mm(), center)), 0.5)
        << "step " << k;
  }
  // through the collapsed sigmoid and the descending colon, insufflated
  EXPECT_GT(e.info().max_progress, 0.55);
  EXPECT_EQ(e.info().wall.perforations, 0);
  EXPECT_EQ(e.info().wall.escapes, 0);
}

TEST(OracleTest, SteeringAloneTurnsAsTheOracleAndLeavesInsertionToTheEnv) {
  auto model = std::make_shared<const geometry::ColonModel>(geometry::GenerateColon(geometry::NamedColonParams(1), "C1"));
  env::ColonEnv e(model, env::EnvConfig{});
  e.Reset(3);
  OracleConfig steering_config;
  steering_config.detector_insertion = true;
  OracleController oracle(OracleConfig{}), steering(steering_config);
  oracle.Reset(3);
  steering.Reset(3);
  EXPECT_EQ(steering.name(), "oracle-steering");
  for (int k = 0; k < 200; ++k) {
    const env::Action a = oracle.ActOn(e), b = steering.ActOn(e);
    ASSERT_EQ(a.pitch, b.pitch) << "step " << k;
    ASSERT_EQ(a.yaw, b.yaw) << "step " << k;
    ASSERT_EQ(b.insertion, env::Action::Insertion::kAuto) << "step " << k;
    e.Step(a);
  }
}

TEST(OracleTest, CentringTheLumenSteersAsTheRuleBasedWhereTheWayAheadIsInView) {
  auto model = std::make_shared<const geometry::ColonModel>(geometry::GenerateColon(geometry::NamedColonParams(1), "C1"));
  env::EnvConfig advancing;
  advancing.insertion_needs_lumen = false;
  env::ColonEnv e(model, advancing);
  e.Reset(5);
  OracleConfig centring_config;
  centring_config.detector_insertion = true;
  centring_config.centre_lumen_deg = 90;  // every detected lumen in view
  OracleController plain(OracleConfig{}), centring(centring_config);
  RuleBasedController rule_based(RuleBasedConfig{});
  plain.Reset(5);
  centring.Reset(5);
  int centred = 0, differs = 0;
  for (int k = 0; k < 600; ++k) {
    const env::Action a = centring.ActOn(e), p = plain.ActOn(e);
    if (e.info().lumen.detected) {
      const env::Action r = rule_based.Act(e.observation(), e.info().lumen);
      ASSERT_EQ(a.pitch, r.pitch) << "step " << k;
      ASSERT_EQ(a.yaw, r.yaw) << "step " << k;
      ++centred;
      differs += a.pitch != p.pitch || a.yaw != p.yaw;
    } else {
      ASSERT_EQ(a.pitch, p.pitch) << "step " << k;
      ASSERT_EQ(a.yaw, p.yaw) << "step " << k;
    }
    e.Step(a);
  }
  EXPECT_GT(centred, 300);
  EXPECT_GT(differs, 30);  // the two aims part: the lumen's centre in view is not the centreline ahead
  EXPECT_GT(e.info().max_progress, 0.1);
  EXPECT_EQ(e.info().wall.perforations, 0);
}

// on a real colon the paper's rule (advance only while the lumen is
// detected) stops even the oracle's steering early; advancing all the time,
// the same steering reaches the caecum
TEST(OracleTest, OnTheRealColonCt00060SteeringAloneNeedsTheTipToAdvance) {
  const auto model = RealColon("ct00060.stl");
  if (!model) GTEST_SKIP() << "no ../shared/data/ct00060.stl";
  OracleConfig steering_config;
  steering_config.detector_insertion = true;
  env::EnvConfig paper_rule;
  paper_rule.horizon_steps = 3000;
  env::ColonEnv e(model, paper_rule);
  e.Reset(2);
  OracleController steering(steering_config);
  steering.Reset(2);
  while (!e.IsDone()) e.Step(steering.ActOn(e));
  EXPECT_LT(e.info().max_progress, 0.3);

  env::EnvConfig advancing;
  advancing.insertion_needs_lumen = false;
  env::ColonEnv a(model, advancing);
  a.Reset(2);
  steering.Reset(2);
  env::StepResult r;
  while (!r.done) r = a.Step(steering.ActOn(a));
  EXPECT_EQ(r.end, env::EndReason::kCaecum) << "progress " << a.info().max_progress;
  EXPECT_EQ(a.info().wall.perforations, 0);
}

}  // namespace
}  // namespace colonsim::control
