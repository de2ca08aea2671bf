#include "colonsim/env/vec_env.h"

#include <gtest/gtest.h>

#include "colonsim/common/thread_pool.h"
#include "colonsim/geometry/generator.h"

namespace colonsim::env {
namespace {

TEST(VecEnvTest, ThreadsDoNotChangeTheEpisodes) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  EnvConfig c;
  c.horizon_steps = 25;  // forces auto-resets inside the run
  ThreadPool pool1(1), pool2(2), pool4(4);  // 4: a thread without an env
  VecEnv one({model}, c, 3, pool1, 7), two({model}, c, 3, pool2, 7), four({model}, c, 3, pool4, 7);
  one.Reset();
  two.Reset();
  four.Reset();
  ASSERT_EQ(one.observations(), two.observations());
  ASSERT_EQ(one.observations(), four.observations());
  int resets = 0;
  for (int k = 0; k < 40; ++k) {
    std::vector<Action> actions(3);
    for (int i = 0; i < 3; ++i) actions[i] = {double((k + i) % 3 - 1), double(k % 2), 0};
    one.Step(actions);
    two.Step(actions);
    four.Step(actions);
    ASSERT_EQ(one.observations(), two.observations()) << "step " << k;
    ASSERT_EQ(one.observations(), four.observations()) << "step " << k;
    ASSERT_EQ(one.rewards(), two.rewards());
    ASSERT_EQ(one.rewards(), four.rewards());
    for (int i = 0; i < 3; ++i) resets += one.dones()[i];
  }
  EXPECT_EQ(resets, 3);  // each env hit its 25-step horizon once
  EXPECT_EQ(one.episodes_started(0), 1);
  // the envs run different episodes
  EXPECT_NE(one.info(0).tip.position_mm, one.info(1).tip.position_mm);
}

// the time limit truncates an episode (it does not terminate it), and the
// env's last observation of it is kept beside the next episode's first
TEST(VecEnvTest, TruncationKeepsTheFinalObservation) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  EnvConfig c;
  c.image_size = 64;
  c.horizon_steps = 4;
  const uint64_t seed = 3;
  ThreadPool pool(2);
  VecEnv envs({model}, c, 2, pool, seed);
  envs.Reset();
  ColonEnv alone(model, c);  // env 1's episode 0 on its own
  alone.Reset(EpisodeSeed(seed, 1, 0));
  const std::vector<Action> actions(2, Action{1, 0, 0});
  for (int k = 0; k < 4; ++k) {
    envs.Step(actions);
    alone.Step(actions[1]);
    const bool last = k == 3;
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(envs.truncated()[i], last) << "step " << k << " env " << i;
      EXPECT_EQ(envs.terminated()[i], 0) << "step " << k << " env " << i;
      EXPECT_EQ(envs.dones()[i], last) << "step " << k << " env " << i;
    }
  }
  EXPECT_EQ(envs.ends()[1], EndReason::kHorizon);
  const std::vector<uint8_t> final_obs(envs.final_observation(1), envs.final_observation(1) + envs.frame_bytes());
  EXPECT_EQ(final_obs, alone.observation().rgb);
  // observations() already holds episode 1's first
  alone.Reset(EpisodeSeed(seed, 1, 1));
  EXPECT_EQ(std::vector<uint8_t>(envs.observations().begin() + envs.frame_bytes(), envs.observations().end()),
            alone.observation().rgb);
  EXPECT_NE(final_obs, alone.observation().rgb);
}

TEST(VecEnvTest, MoreColonsThanEnvsTakeTurns) {
  // a generated distribution: 3 colons, 2 envs; every colon must be run, in
  // the documented order, and an env rebuilt for another colon must still
  // give the episode its seed gives
  std::vector<std::shared_ptr<const geometry::ColonModel>> models;
  for (int k = 0; k < 3; ++k) {
    geometry::GeneratorParams p;
    p.seed = 100 + k;
    p.complexity = 0.2 * k;
    models.push_back(std::make_shared<const geometry::ColonModel>(geometry::GenerateColon(p, "g" + std::to_string(k))));
  }
  EnvConfig c;
  c.horizon_steps = 3;
  const uint64_t seed = 5;
  ThreadPool pool(2);
  VecEnv envs(models, c, 2, pool, seed);
  envs.Reset();
  std::vector<std::string> seen[2];
  for (int i = 0; i < 2; ++i) seen[i].push_back(envs.model(i).name);
  const std::vector<Action> still(2);
  for (int k = 0; k < 9; ++k) {
    envs.Step(still);
    for (int i = 0; i < 2; ++i)
      if (envs.dones()[i]) seen[i].push_back(envs.model(i).name);
  }
  for (int i = 0; i < 2; ++i) {
    ASSERT_EQ(seen[i].size(), 4u);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(seen[i][k], models[(i + 2 * k + seed) % 3]->name) << i << " " << k;
  }
  // env 1's episode 3 as a fresh env of that colon plays it
  ColonEnv fresh(models[(1 + 2 * 3 + seed) % 3], c);
  fresh.Reset(EpisodeSeed(seed, 1, 3));
  EXPECT_EQ(fresh.observation().rgb,
            std::vector<uint8_t>(envs.observations().begin() + envs.frame_bytes(), envs.observations().end()));
}

}  // namespace
}  // namespace colonsim::env
