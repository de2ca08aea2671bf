#include "colonsim/rl/ppo_loss.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace colonsim::rl {
namespace {

struct Case {
  int n = 5;  // samples
  std::vector<float> logits, values, old_logp, old_values, adv, ret;
  std::vector<int32_t> actions;
  std::vector<int32_t> teacher;  // [n, 3] or empty: no teacher
  LossInput Input() const {
    LossInput in;
    in.n = n;
    in.logits = logits.data();
    in.values = values.data();
    in.actions = actions.data();
    in.old_logp = old_logp.data();
    in.old_values = old_values.data();
    in.advantages = adv.data();
    in.returns = ret.data();
    in.teacher_actions = teacher.empty() ? nullptr : teacher.data();
    return in;
  }
};

Case RandomCase(uint64_t seed, double old_logp_shift) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0, 1);
  std::uniform_int_distribution<int> a(0, 2);
  Case c;
  for (int i = 0; i < c.n * 9; ++i) c.logits.push_back(g(rng));
  for (int i = 0; i < c.n; ++i) {
    c.values.push_back(g(rng));
    c.old_values.push_back(c.values.back() + 0.1f * g(rng));
    c.adv.push_back(g(rng));
    c.ret.push_back(g(rng));
    c.old_logp.push_back(-3.3f + static_cast<float>(old_logp_shift) * g(rng));
  }
  for (int i = 0; i < c.n * 3; ++i) c.actions.push_back(a(rng));
  return c;
}

// central differences of the loss against the analytic gradient
void CheckGradient(const Case& base, const PpoCoefs& k) {
  std::vector<float> dl(base.n * 9), dv(base.n);
  PpoLoss(base.Input(), k, dl.data(), dv.data());
  const float h = 1e-3f;
  for (int i = 0; i < base.n * 9; ++i) {
    Case p = base, m = base;
    p.logits[i] += h;
    m.logits[i] -= h;
    std::vector<float> s1(base.n * 9), s2(base.n);
    const double fd = (PpoLoss(p.Input(), k, s1.data(), s2.data()).loss -
                       PpoLoss(m.Input(), k, s1.data(), s2.data()).loss) / (2 * h);
    EXPECT_NEAR(dl[i], fd, 2e-3 + 2e-2 * std::abs(fd)) << "logit " << i;
  }
  for (int i = 0; i < base.n; ++i) {
    Case p = base, m = base;
    p.values[i] += h;
    m.values[i] -= h;
    std::vector<float> s1(base.n * 9), s2(base.n);
    const double fd = (PpoLoss(p.Input(), k, s1.data(), s2.data()).loss -
                       PpoLoss(m.Input(), k, s1.data(), s2.data()).loss) / (2 * h);
    EXPECT_NEAR(dv[i], fd, 2e-3 + 2e-2 * std::abs(fd)) << "value " << i;
  }
}

TEST(PpoLossTest, GradientMatchesFiniteDifferencesInsideTheClip) {
  // old log-probs near the new ones: ratios near 1, nothing clipped
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Case c = RandomCase(seed, 0.0);
    // put the old log-prob exactly at the current one
    std::vector<float> dl(c.n * 9), dv(c.n);
    for (int s = 0; s < c.n; ++s) {
      double lp = 0;
      for (int b = 0; b < 3; ++b) {
        const float* z = &c.logits[s * 9 + 3 * b];
        const double m = std::max({z[0], z[1], z[2]});
        double sum = 0;
        for (int j = 0; j < 3; ++j) sum += std::exp(z[j] - m);
        lp += z[c.actions[s * 3 + b]] - m - std::log(sum);
      }
      c.old_logp[s] = static_cast<float>(lp + 0.05);
      c.old_values[s] = c.values[s];
    }
    CheckGradient(c, PpoCoefs{0.2, 0.5, 0.01});
  }
}

TEST(PpoLossTest, GradientMatchesFiniteDifferencesWithClipping) {
  // widely spread old log-probs: many ratios outside [0.8, 1.2]
  for (uint64_t seed = 4; seed <= 6; ++seed) CheckGradient(RandomCase(seed, 1.5), PpoCoefs{0.2, 0.5, 0.05});
}

TEST(PpoLossTest, ClippedRatioGivesNoPolicyGradient) {
  Case c = RandomCase(9, 0.0);
  c.n = 1;
  c.old_logp[0] = -30;  // ratio enormous
  c.adv[0] = 1;         // and positive advantage: clipped at 1 + eps
  std::vector<float> dl(9), dv(1);
  const LossStats s = PpoLoss(c.Input(), PpoCoefs{0.2, 0.5, 0.0}, dl.data(), dv.data());
  for (float d : dl) EXPECT_EQ(d, 0.f);
  EXPECT_NEAR(s.policy, -1.2, 1e-6);
  EXPECT_NEAR(s.clip_fraction, 1.0, 1e-12);
}

TEST(PpoLossTest, MaskedSamplesDoNotCount) {
  Case c = RandomCase(11, 0.3);
  std::vector<uint8_t> mask = {1, 0, 1, 0, 1};
  LossInput in = c.Input();
  in.mask = mask.data();
  std::vector<float> dl(c.n * 9), dv(c.n);
  PpoLoss(in, PpoCoefs{}, dl.data(), dv.data());
  for (int j = 0; j < 9; ++j) EXPECT_EQ(dl[9 + j], 0.f);
  EXPECT_EQ(dv[3], 0.f);
  EXPECT_NE(dv[2], 0.f);
}

// samples 0, 2, 3 have a teacher action, 1 and 4 none
Case TaughtCase(uint64_t seed) {
  Case c = RandomCase(seed, 0.5);
  std::mt19937_64 rng(seed + 100);
  std::uniform_int_distribution<int> a(0, 2);
  for (int s = 0; s < c.n; ++s)
    for (int b = 0; b < 3; ++b) c.teacher.push_back(s == 1 || s == 4 ? -1 : a(rng));
  return c;
}

TEST(PpoLossTest, TeacherTermIsTheMeanCrossEntropyToTheTeachersActions) {
  const Case c = TaughtCase(21);
  std::vector<float> dl(c.n * 9), dv(c.n);
  Case untaught = c;
  untaught.teacher.clear();
  const PpoCoefs k{0.2, 0.5, 0.01, 0.7};
  const LossStats with = PpoLoss(c.Input(), k, dl.data(), dv.data());
  const LossStats without = PpoLoss(untaught.Input(), k, dl.data(), dv.data());
  double ce = 0;
  for (int s : {0, 2, 3})
    for (int b = 0; b < 3; ++b) {
      const float* z = &c.logits[s * 9 + 3 * b];
      double sum = 0;
      for (int j = 0; j < 3; ++j) sum += std::exp(z[j]);
      ce -= z[c.teacher[s * 3 + b]] - std::log(sum);
    }
  EXPECT_NEAR(with.teacher, ce / 3, 1e-6);  // the loss's softmax is in float
  EXPECT_EQ(without.teacher, 0.0);
  EXPECT_NEAR(with.loss - without.loss, 0.7 * ce / 3, 1e-6);
  EXPECT_EQ(with.policy, without.policy);
}

TEST(PpoLossTest, GradientMatchesFiniteDifferencesWithATeacher) {
  for (uint64_t seed = 22; seed <= 24; ++seed) CheckGradient(TaughtCase(seed), PpoCoefs{0.2, 0.5, 0.01, 0.7});
}

}  // namespace
}  // namespace colonsim::rl
