#include "colonsim/control/policy_runner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace colonsim::control {
namespace {

TEST(ChooseActionsTest, SamplesTheSoftmaxAndReturnsItsLogProb) {
  std::mt19937_64 rng(3);
  const std::vector<float> logits = {0.f, std::log(2.f), std::log(7.f), 5.f, 5.f, 5.f};
  int counts[3] = {0, 0, 0};
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    int32_t a[2];
    const float lp = ChooseActions(logits, /*deterministic=*/false, rng, a);
    ++counts[a[0]];
    const double expect = std::log((a[0] == 0 ? 1.0 : a[0] == 1 ? 2.0 : 7.0) / 10.0) + std::log(1.0 / 3);
    ASSERT_NEAR(lp, expect, 1e-5);
  }
  EXPECT_NEAR(counts[0] / double(n), 0.1, 0.01);
  EXPECT_NEAR(counts[1] / double(n), 0.2, 0.01);
  EXPECT_NEAR(counts[2] / double(n), 0.7, 0.01);
}

TEST(ChooseActionsTest, DeterministicTakesTheLargestLogitWithoutADraw) {
  std::mt19937_64 rng(3), untouched(3);
  const std::vector<float> logits = {0.f, std::log(2.f), std::log(7.f), 1.f, 1.f, 0.f};
  int32_t a[2];
  const float lp = ChooseActions(logits, /*deterministic=*/true, rng, a);
  EXPECT_EQ(a[0], 2);
  EXPECT_EQ(a[1], 0);  // a tie goes to the first
  const double second = 1.0 - std::log(2 * std::exp(1.0) + 1.0);
  EXPECT_NEAR(lp, std::log(0.7) + second, 1e-6);
  EXPECT_EQ(rng, untouched);
}

TEST(ToEnvActionTest, MapsBranchIndicesToRotations) {
  const int32_t a[3] = {0, 1, 2};
  const env::Action act = ToEnvAction(a);
  EXPECT_EQ(act.pitch, -1.0);
  EXPECT_EQ(act.yaw, 0.0);
  EXPECT_EQ(act.roll, 1.0);
}

class PolicyRunnerTest : public ::testing::Test {
 protected:
  PolicyRunnerTest() : net_(Config()) { net_.InitParams(5); }
  static nn::NetConfig Config() {
    nn::NetConfig c;
    c.input_size = 36;
    c.hidden = 12;
    c.lstm = 10;
    c.use_prev_action = true;
    return c;
  }
  // kEnvs random frames
  std::vector<uint8_t> Frames(uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::vector<uint8_t> f(static_cast<size_t>(kEnvs) * 36 * 36 * 3);
    for (auto& p : f) p = static_cast<uint8_t>(rng());
    return f;
  }
  static constexpr int kEnvs = 2;
  nn::Net net_;
};

TEST_F(PolicyRunnerTest, CarriesTheMemoryAndResetsOnlyTheDoneEnvs) {
  PolicyRunner runner(&net_, kEnvs);
  std::mt19937_64 rng(1);
  for (int e = 0; e < kEnvs; ++e) EXPECT_EQ(runner.actions(e)[0], -1);
  runner.Step(Frames(1).data(), false, rng);
  runner.Step(Frames(2).data(), false, rng);
  const std::vector<float> h0(runner.h(0).begin(), runner.h(0).end());
  EXPECT_NE(h0, std::vector<float>(h0.size(), 0.f));
  for (int e = 0; e < kEnvs; ++e) {
    EXPECT_GE(runner.actions(e)[0], 0);
    EXPECT_LT(runner.log_prob(e), 0.f);
  }
  const uint8_t done[kEnvs] = {0, 1};
  runner.Reset(done);
  EXPECT_EQ(std::vector<float>(runner.h(0).begin(), runner.h(0).end()), h0);
  EXPECT_GE(runner.actions(0)[0], 0);
  for (float v : runner.h(1)) EXPECT_EQ(v, 0.f);
  for (float v : runner.c(1)) EXPECT_EQ(v, 0.f);
  for (int32_t a : runner.actions(1)) EXPECT_EQ(a, -1);
}

// a peek is the value the next step would give, and leaves the memory be
TEST_F(PolicyRunnerTest, PeekValuesLeavesTheMemory) {
  PolicyRunner runner(&net_, kEnvs);
  std::mt19937_64 rng(1);
  runner.Step(Frames(1).data(), false, rng);
  const std::vector<float> h1(runner.h(1).begin(), runner.h(1).end());
  const std::vector<int32_t> a1(runner.actions(1).begin(), runner.actions(1).end());
  const std::vector<uint8_t> next = Frames(2);
  const int env1[] = {1};
  const float peeked = runner.PeekValues(env1, &next[next.size() / kEnvs])[0];
  EXPECT_EQ(std::vector<float>(runner.h(1).begin(), runner.h(1).end()), h1);
  EXPECT_EQ(std::vector<int32_t>(runner.actions(1).begin(), runner.actions(1).end()), a1);
  runner.Step(next.data(), false, rng);
  EXPECT_NEAR(runner.value(1), peeked, 1e-5);
}

}  // namespace
}  // namespace colonsim::control
