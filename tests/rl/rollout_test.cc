#include "colonsim/rl/rollout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "colonsim/common/thread_pool.h"
#include "colonsim/env/colon_env.h"
#include "colonsim/env/vec_env.h"
#include "colonsim/geometry/generator.h"

namespace colonsim::rl {
namespace {

// one env, 6 steps, three episodes: A (steps 0-1) reaches a terminal state,
// B (steps 2-3) is cut by the time limit, C (steps 4-5) runs on past the
// rollout. gamma = lambda = 0.5 keep every number exact in float.
TEST(GaeTest, MatchesAHandComputedExample) {
  RolloutBuffer b;
  b.Allocate(1, 6, 6, 3, 1, 1);
  b.rewards = {1, 2, 1, 3, 0, 1};
  b.values = {0.5f, 1, 0.25f, 2, 1, 0.5f};
  b.terminated = {0, 1, 0, 0, 0, 0};
  b.truncated = {0, 0, 0, 1, 0, 0};
  b.final_values = {0, 0, 0, 4, 0, 0};  // V of the state B stopped in
  b.bootstrap = {2};                    // V of the state after step 5
  ComputeGae(0.5, 0.5, &b);
  // delta_t = r_t + gamma V(next) - V(s_t); A_t = delta_t + gamma lambda A_t+1
  // within an episode (gamma lambda = 0.25), A_t = delta_t at its last step
  //   t=5: V(next) = bootstrap 2:      delta = 1 + 0.5*2 - 0.5   =  1.5    A =  1.5
  //   t=4: V(next) = V(s5) 0.5:        delta = 0 + 0.5*0.5 - 1   = -0.75   A = -0.75 + 0.25*1.5 = -0.375
  //   t=3: truncated, V(final) 4:      delta = 3 + 0.5*4 - 2     =  3      A =  3 (B ends)
  //   t=2: V(next) = V(s3) 2:          delta = 1 + 0.5*2 - 0.25  =  1.75   A =  1.75 + 0.25*3 = 2.5
  //   t=1: terminated, V(next) = 0:    delta = 2 - 1             =  1      A =  1 (A ends)
  //   t=0: V(next) = V(s1) 1:          delta = 1 + 0.5*1 - 0.5   =  1      A =  1 + 0.25*1 = 1.25
  const std::vector<float> advantages = {1.25f, 1, 2.5f, 3, -0.375f, 1.5f};
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(b.advantages[t], advantages[t]) << "step " << t;
    EXPECT_EQ(b.returns[t], advantages[t] + b.values[t]) << "step " << t;
  }
}

// a truncated episode's final value is the policy's value of the env's last
// observation under the memory the episode reached, recomputed here by
// replaying env 1's episode step by step on its own
// C0, and a small network on 64 px frames
std::shared_ptr<const geometry::ColonModel> C0() {
  return std::make_shared<const geometry::ColonModel>(geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
}
nn::NetConfig SmallNet() {
  nn::NetConfig nc;
  nc.input_size = 64;
  nc.hidden = 12;
  nc.lstm = 10;
  return nc;
}

TEST(RolloutCollectorTest, TruncatedEpisodeBootstrapsFromItsFinalState) {
  auto model = C0();
  env::EnvConfig ec;
  ec.image_size = 64;
  ec.horizon_steps = 5;  // both envs are truncated after step 4
  const nn::NetConfig nc = SmallNet();
  nn::Net net(nc);
  net.InitParams(4);
  const uint64_t run_seed = 7;
  ThreadPool pool(1);
  env::VecEnv envs({model}, ec, 2, pool, run_seed);
  RolloutCollector collector(&envs, &net, 3);
  collector.Restart();
  RolloutBuffer b;
  const int T = 8, frame = envs.frame_bytes();
  b.Allocate(2, T, 4, net.shape().num_branches, nc.lstm, frame);
  collector.Collect(&b);
  for (int s = 0; s < b.samples(); ++s) {
    const int t = s % T;
    EXPECT_EQ(b.truncated[s], t == 4) << "sample " << s;
    EXPECT_EQ(b.terminated[s], 0) << "sample " << s;
    EXPECT_EQ(b.starts[s], t == 0 || t == 5) << "sample " << s;
    if (t != 4) {
      EXPECT_EQ(b.final_values[s], 0.f) << "sample " << s;
    }
  }

  const int e = 1;
  env::ColonEnv replay(model, ec);
  replay.Reset(env::EpisodeSeed(run_seed, e, 0));
  std::vector<float> h(nc.lstm, 0.f), c(nc.lstm, 0.f), logits(net.shape().act_dim);
  float value = 0;
  auto infer = [&](const uint8_t* obs) {
    nn::SeqBatch in;
    in.num_seqs = 1;
    in.obs = obs;
    in.h0 = h.data();
    in.c0 = c.data();
    net.Infer(in, logits.data(), &value, h.data(), c.data());
  };
  for (int t = 0; t < 5; ++t) {
    const int s = e * T + t;
    ASSERT_EQ(std::memcmp(replay.observation().rgb.data(), &b.obs[size_t(s) * frame], frame), 0) << "step " << t;
    infer(replay.observation().rgb.data());
    EXPECT_NEAR(value, b.values[s], 1e-5) << "step " << t;
    const int32_t* a = &b.actions[s * 3];
    replay.Step(env::Action{double(a[0] - 1), double(a[1] - 1), double(a[2] - 1)});
  }
  // the final observation is not the next episode's first, which the buffer holds
  EXPECT_NE(std::memcmp(replay.observation().rgb.data(), &b.obs[size_t(e * T + 5) * frame], frame), 0);
  const std::vector<uint8_t> final_obs = replay.observation().rgb;
  infer(final_obs.data());
  EXPECT_NEAR(b.final_values[e * T + 4], value, 1e-5);
  // the memory matters: from a zeroed one the value is another
  std::fill(h.begin(), h.end(), 0.f);
  std::fill(c.begin(), c.end(), 0.f);
  infer(final_obs.data());
  EXPECT_GT(std::abs(b.final_values[e * T + 4] - value), 1e-4) << "zero-memory value " << value;
}

// with a teacher, each step's teacher action is what an oracle following the
// same episode answers in that state, as branch indices; without, none
TEST(RolloutCollectorTest, TeacherActionsAreTheOraclesInTheStatesThePolicyReached) {
  auto model = C0();
  env::EnvConfig ec;
  ec.image_size = 64;
  const nn::NetConfig nc = SmallNet();
  nn::Net net(nc);
  net.InitParams(4);
  const uint64_t run_seed = 7;
  ThreadPool pool(1);
  env::VecEnv envs({model}, ec, 1, pool, run_seed);
  const int T = 12;
  RolloutBuffer plain;
  plain.Allocate(1, T, 4, 3, nc.lstm, envs.frame_bytes());
  {
    RolloutCollector collector(&envs, &net, 3);
    collector.Restart();
    collector.Collect(&plain);
  }
  for (int32_t a : plain.teacher_actions) EXPECT_EQ(a, -1);

  RolloutCollector collector(&envs, &net, 3);
  collector.SetTeacher(control::OracleConfig());
  collector.Restart();
  RolloutBuffer b;
  b.Allocate(1, T, 4, 3, nc.lstm, envs.frame_bytes());
  collector.Collect(&b);
  // the teacher only watches: the policy's episode is the same
  EXPECT_EQ(b.actions, plain.actions);
  env::ColonEnv replay(model, ec);
  replay.Reset(env::EpisodeSeed(run_seed, 0, 0));
  control::OracleController oracle{control::OracleConfig()};
  oracle.Reset(0);
  int turning = 0;
  for (int t = 0; t < T; ++t) {
    const env::Action o = oracle.ActOn(replay);
    const int32_t* a = &b.teacher_actions[t * 3];
    EXPECT_EQ(a[0], int(o.pitch) + 1) << "step " << t;
    EXPECT_EQ(a[1], int(o.yaw) + 1) << "step " << t;
    EXPECT_EQ(a[2], 1) << "step " << t;  // the oracle never rolls
    turning += a[0] != 1 || a[1] != 1;
    const int32_t* p = &b.actions[t * 3];
    replay.Step(env::Action{double(p[0] - 1), double(p[1] - 1), double(p[2] - 1)});
  }
  EXPECT_GT(turning, 0) << "a random policy drifts off the centreline and the oracle steers back";
}

// blind-only teaching keeps the oracle's actions only where the detector sees
// no lumen: none in C0's rectum, where it sees the way on, all of them where
// a detector that needs the whole crop to be dark sees nothing
TEST(RolloutCollectorTest, BlindOnlyTeachesWhereTheDetectorSeesNoLumen) {
  auto model = C0();
  const nn::NetConfig nc = SmallNet();
  nn::Net net(nc);
  net.InitParams(4);
  ThreadPool pool(1);
  const int T = 12;
  auto collect = [&](const env::EnvConfig& ec, bool blind_only) {
    env::VecEnv envs({model}, ec, 1, pool, 7);
    RolloutCollector collector(&envs, &net, 3);
    collector.SetTeacher(control::OracleConfig(), blind_only);
    collector.Restart();
    RolloutBuffer b;
    b.Allocate(1, T, 4, 3, nc.lstm, envs.frame_bytes());
    collector.Collect(&b);
    return b.teacher_actions;
  };
  env::EnvConfig sees;
  sees.image_size = 64;
  for (int32_t a : collect(sees, true)) EXPECT_EQ(a, -1);
  for (int32_t a : collect(sees, false)) EXPECT_GE(a, 0);
  env::EnvConfig blind = sees;
  blind.lumen.min_area = 1.0;
  EXPECT_EQ(collect(blind, true), collect(blind, false));
}

}  // namespace
}  // namespace colonsim::rl
