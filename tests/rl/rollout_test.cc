#include "colonsim/rl/rollout.h"

#include <gtest/gtest.h>

#include <cmath>

namespace colonsim::rl {
namespace {

TEST(GaeTest, MatchesAHandComputedExample) {
  RolloutBuffer b;
  b.Allocate(1, 3, 3, 3, 1, 1);
  b.rewards = {1, 0, 2};
  b.values = {0.5f, 0.2f, 0.1f};
  b.dones = {0, 1, 0};  // the episode ends after step 1; a new one starts at 2
  b.bootstrap = {0.4f};
  const double g = 0.9, l = 0.8;
  ComputeGae(g, l, &b);
  const double d2 = 2 + g * 0.4 - 0.1;
  const double d1 = 0 - 0.2;  // terminal: no bootstrap
  const double d0 = 1 + g * 0.2 - 0.5;
  EXPECT_NEAR(b.advantages[2], d2, 1e-6);
  EXPECT_NEAR(b.advantages[1], d1, 1e-6);
  EXPECT_NEAR(b.advantages[0], d0 + g * l * d1, 1e-6);
  EXPECT_NEAR(b.returns[0], b.advantages[0] + 0.5, 1e-6);
}

TEST(SampleActionsTest, FollowsTheSoftmaxAndReturnsItsLogProb) {
  std::mt19937_64 rng(3);
  const float logits[6] = {0.f, std::log(2.f), std::log(7.f), 5.f, 5.f, 5.f};
  int counts[3] = {0, 0, 0};
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    int32_t a[2];
    const float lp = SampleActions(logits, 2, rng, a);
    ++counts[a[0]];
    const double expect = std::log((a[0] == 0 ? 1.0 : a[0] == 1 ? 2.0 : 7.0) / 10.0) + std::log(1.0 / 3);
    ASSERT_NEAR(lp, expect, 1e-5);
  }
  EXPECT_NEAR(counts[0] / double(n), 0.1, 0.01);
  EXPECT_NEAR(counts[1] / double(n), 0.2, 0.01);
  EXPECT_NEAR(counts[2] / double(n), 0.7, 0.01);
}

}  // namespace
}  // namespace colonsim::rl
