#include "colonsim/env/vec_env.h"

#include <gtest/gtest.h>

#include "colonsim/geometry/generator.h"

namespace colonsim::env {
namespace {

TEST(VecEnvTest, ThreadsDoNotChangeTheEpisodes) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  EnvConfig c;
  c.horizon_steps = 25;  // forces auto-resets inside the run
  VecEnv one({model}, c, 3, 1, 7), two({model}, c, 3, 2, 7);
  one.Reset();
  two.Reset();
  ASSERT_EQ(one.observations(), two.observations());
  int resets = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<Action> actions(3);
    for (int i = 0; i < 3; ++i) actions[i] = {double((k + i) % 3 - 1), double(k % 2), 0};
    one.Step(actions);
    two.Step(actions);
    ASSERT_EQ(one.observations(), two.observations()) << "step " << k;
    ASSERT_EQ(one.rewards(), two.rewards());
    for (int i = 0; i < 3; ++i) resets += one.dones()[i];
  }
  EXPECT_EQ(resets, 3);  // each env hit its 25-step horizon once
  EXPECT_EQ(one.episodes_started(0), 1);
  // the envs run different episodes
  EXPECT_NE(one.info(0).tip.position_mm, one.info(1).tip.position_mm);
}

}  // namespace
}  // namespace colonsim::env
