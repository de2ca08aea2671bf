// The oracle: it certifies a generated colon end to end, and on a real CT
// colon (as taken in: repaired, insufflated) the world keeps it inside the
// wall at every step while it drives.
#include <gtest/gtest.h>

#include <filesystem>

#include "colonsim/control/controller.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/geometry/io.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::control {
namespace {

TEST(OracleTest, ReachesTheCaecumOfC1WithoutPerforating) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(1), "C1"));
  env::ColonEnv e(model, env::EnvConfig{});
  e.Reset(3);
  OracleController oracle(OracleConfig{});
  oracle.Reset(3);
  env::StepResult r;
  while (!r.done) r = e.Step(oracle.ActOn(e));
  EXPECT_EQ(r.end, env::EndReason::kCaecum) << "progress " << e.info().max_progress;
  EXPECT_EQ(e.info().wall.perforations, 0);
  EXPECT_EQ(e.info().wall.escapes, 0);
}

TEST(OracleTest, OnTheRealColonCt00090EveryStepEndsInsideTheWall) {
  const std::string path = std::string(COLONSIM_ROOT) + "/../shared/data/ct00090.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  auto model = std::make_shared<const geometry::ColonModel>(geometry::LoadColon(path));
  env::ColonEnv e(model, env::EnvConfig{});
  e.Reset(1);
  OracleController oracle(OracleConfig{});
  oracle.Reset(1);
  const double half_length = 0.5 * e.config().physics.capsule.length_mm;
  for (int k = 0; k < 900 && !e.IsDone(); ++k) {
    e.Step(oracle.ActOn(e));
    const geometry::Pose tip = e.info().tip;
    const Eigen::Vector3d center = tip.position_mm - half_length * tip.Forward();
    ASSERT_TRUE(geometry::InsideSurface(model->mesh, e.world().surface_vertices_mm(), center)) << "step " << k;
  }
  // it gets well into the sigmoid (a collapsed colon would hold it at the rectum)
  EXPECT_GT(e.info().max_progress, 0.08);
}

}  // namespace
}  // namespace colonsim::control
