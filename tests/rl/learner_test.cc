#include "colonsim/rl/learner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "colonsim/common/config.h"
#include "colonsim/common/error.h"
#include "colonsim/rl/ppo_config.h"

namespace colonsim::rl {
namespace {

// a network small enough to train in a test: 36 px in, 12 dense, 10 LSTM
nn::NetConfig SmallNet() {
  nn::NetConfig c;
  c.input_size = 36;
  c.hidden = 12;
  c.lstm = 10;
  return c;
}

// 2 envs x 8 steps in sequences of 4 = 4 sequences, one minibatch of all 16
// samples and one epoch: Update takes exactly one gradient step on the batch
PpoConfig OneStep() {
  PpoConfig p;
  p.num_envs = 2;
  p.time_horizon = 8;
  p.sequence_length = 4;
  p.minibatch_size = 16;
  p.epochs = 1;
  p.learning_rate = 1e-4;
  p.lr_schedule = p.entropy_schedule = p.clip_schedule = Schedule::kConstant;
  return p;
}

// what the network now says about the buffer's samples: logits and values
// of all its sequences, as the learner feeds them
struct Outputs {
  std::vector<float> logits, values;
};

Outputs Evaluate(nn::Net& net, const RolloutBuffer& b) {
  Outputs o;
  o.logits.resize(b.samples() * net.shape().act_dim);
  o.values.resize(b.samples());
  nn::SeqBatch in;
  in.num_seqs = b.sequences();
  in.seq_len = b.seq_len;
  in.obs = b.obs.data();
  in.h0 = b.h0.data();
  in.c0 = b.c0.data();
  in.episode_start = b.starts.data();
  net.TrainForward(in, o.logits.data(), o.values.data());
  return o;
}

// log-probability of each sample's actions (summed over the branches)
std::vector<double> ActionLogProbs(const Outputs& o, const RolloutBuffer& b) {
  std::vector<double> out(b.samples());
  for (int s = 0; s < b.samples(); ++s)
    for (int k = 0; k < b.branches; ++k) {
      const float* z = &o.logits[(s * b.branches + k) * 3];
      const double m = std::max({z[0], z[1], z[2]});
      const double log_sum = m + std::log(std::exp(z[0] - m) + std::exp(z[1] - m) + std::exp(z[2] - m));
      out[s] += z[b.actions[s * b.branches + k]] - log_sum;
    }
  return out;
}

// the PPO loss of the buffer under the network's outputs `o`
LossStats BatchLoss(const Outputs& o, const RolloutBuffer& b, const PpoConfig& p) {
  LossInput li;
  li.n = b.samples();
  li.logits = o.logits.data();
  li.values = o.values.data();
  li.actions = b.actions.data();
  li.old_logp = b.logp.data();
  li.old_values = b.values.data();
  li.advantages = b.advantages.data();
  li.returns = b.returns.data();
  std::vector<float> dlogits(o.logits.size()), dvalues(o.values.size());
  return PpoLoss(li, PpoCoefs{p.clip_epsilon, p.value_coef, p.entropy_coef}, dlogits.data(), dvalues.data());
}

TEST(LearnerTest, OneUpdateFollowsTheAdvantagesAndLowersTheClippedLoss) {
  nn::Net net(SmallNet());
  net.InitParams(5);
  const PpoConfig ppo = OneStep();
  RolloutBuffer b;
  b.Allocate(ppo.num_envs, ppo.time_horizon, ppo.sequence_length, net.shape().num_branches, net.shape().lstm,
             36 * 36 * 3);
  // random frames; each env's episode starts at its step 0 and a second one
  // at step 5 of env 1. Even samples took action 0 on every branch and were
  // better than expected (advantage +1), odd ones action 2 and were worse
  // (-1); the normalisation over the buffer keeps them at +-1.
  std::mt19937_64 rng(9);
  for (auto& v : b.obs) v = static_cast<uint8_t>(rng());
  b.starts[0] = b.starts[8] = b.starts[8 + 5] = 1;
  for (int s = 0; s < b.samples(); ++s) {
    b.advantages[s] = s % 2 == 0 ? 1.f : -1.f;
    std::fill_n(&b.actions[s * b.branches], b.branches, s % 2 == 0 ? 0 : 2);
  }
  // as collected: log-probs and values of the collecting (= current)
  // network, so every ratio starts at 1; returns equal to the values, so the
  // value loss starts at 0
  const Outputs before = Evaluate(net, b);
  const std::vector<double> logp_before = ActionLogProbs(before, b);
  for (int s = 0; s < b.samples(); ++s) {
    b.logp[s] = static_cast<float>(logp_before[s]);
    b.values[s] = b.returns[s] = before.values[s];
  }
  const LossStats loss_before = BatchLoss(before, b, ppo);

  Learner learner(&net, ppo);
  std::mt19937_64 shuffle(1);
  const UpdateStats st = learner.Update(b, 0.0, shuffle);
  ASSERT_EQ(st.minibatches, 1);
  // the update's own loss is the loss of the batch before its step
  EXPECT_NEAR(st.loss.loss, loss_before.loss, 1e-6);
  EXPECT_GT(st.grad_norm, 0.0);

  const Outputs after = Evaluate(net, b);
  const std::vector<double> logp_after = ActionLogProbs(after, b);
  for (int s = 0; s < b.samples(); ++s) {
    if (b.advantages[s] > 0) {
      EXPECT_GT(logp_after[s], logp_before[s]) << "sample " << s << " (advantage +1)";
    } else {
      EXPECT_LT(logp_after[s], logp_before[s]) << "sample " << s << " (advantage -1)";
    }
  }
  const LossStats loss_after = BatchLoss(after, b, ppo);
  EXPECT_LT(loss_after.policy, loss_before.policy);
  EXPECT_LT(loss_after.loss, loss_before.loss);
}

// the teacher's weight: teacher_coef at teacher_from, linearly to 0 at
// teacher_until, 0 outside; from 0 by default, as a run taught from its start
TEST(LearnerTest, TeacherWeightFallsBetweenItsShares) {
  PpoConfig c;
  c.teacher_coef = 2.0;
  c.teacher_until = 0.5;
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.25), 1.0);
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.9), 0.0);
  c.teacher_from = 0.7;  // a branch at 70% of the run, taught over the next 20%
  c.teacher_until = 0.9;
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.69), 0.0);
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.7), 2.0);
  EXPECT_NEAR(TeacherCoef(c, 0.8), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(TeacherCoef(c, 0.95), 0.0);
  // a window that ends before it starts is refused, naming both keys
  try {
    FromConfig(Config::LoadString("ppo:\n  teacher_from: 0.6\n  teacher_until: 0.5\nstages:\n  - colons: C0\n", "t"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("teacher_until"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("teacher_from"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace colonsim::rl
