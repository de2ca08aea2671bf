// Adam: one step against the formula by hand, and a two-thread step that is
// the one-thread step to the bit, whether or not the worker wakes in time.
#include "colonsim/nn/optim.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "colonsim/common/thread_pool.h"
#include "nn_test_util.h"

namespace colonsim::nn {
namespace {

TEST(NnOptimTest, FirstStepMovesEachParameterByTheLearningRate) {
  // step 1: mhat = g, vhat = g^2, so p moves by lr * g / (|g| + eps)
  std::vector<float> p = {1.0f, -2.0f, 0.5f}, g = {0.3f, -4.0f, 0.0f};
  Adam adam(p.size());
  adam.Step(p.data(), g.data(), 0.01f);
  EXPECT_NEAR(p[0], 1.0f - 0.01f, 1e-6);
  EXPECT_NEAR(p[1], -2.0f + 0.01f, 1e-6);
  EXPECT_EQ(p[2], 0.5f);  // no gradient, no move
  EXPECT_EQ(adam.step(), 1);
}

TEST(NnOptimTest, TwoThreadStepsAreTheOneThreadStepsWithABusyCore) {
  constexpr size_t kN = 200003;  // not a multiple of the chunk
  std::mt19937 rng(5);
  std::normal_distribution<float> normal;
  std::vector<float> p0(kN), g(kN);
  for (size_t i = 0; i < kN; ++i) p0[i] = normal(rng), g[i] = normal(rng);
  std::vector<float> p1 = p0, p2 = p0, g1 = g, g2 = g;
  Adam one(kN), two(kN);
  ThreadPool pool(2);
  test::BusyThread busy;  // the worker often wakes after the caller is done
  int differing_steps = 0;
  for (int s = 0; s < 300; ++s) {
    one.Step(p1.data(), g1.data(), 1e-3f, nullptr, 0.5f);
    two.Step(p2.data(), g2.data(), 1e-3f, &pool, 0.5f);
    differing_steps += p1 != p2;
  }
  EXPECT_EQ(differing_steps, 0);
  EXPECT_NE(p1, p0);
}

}  // namespace
}  // namespace colonsim::nn
