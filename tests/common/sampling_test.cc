#include "colonsim/common/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace colonsim {
namespace {

TEST(SoftmaxTest, SumsToOneAndFollowsTheLogits) {
  const float z[4] = {0.f, std::log(2.f), std::log(7.f), -80.f};
  double p[4];
  Softmax(z, p);
  EXPECT_NEAR(std::accumulate(p, p + 4, 0.0), 1.0, 1e-15);
  EXPECT_NEAR(p[0], 0.1, 1e-7);
  EXPECT_NEAR(p[1], 0.2, 1e-7);
  EXPECT_NEAR(p[2], 0.7, 1e-7);
  EXPECT_GT(p[3], 0);
  // large logits do not overflow: only their differences count
  const float big[3] = {1000.f, 1000.f, 1000.f};
  Softmax(big, p);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(p[j], 1.0 / 3, 1e-15);
}

TEST(LogSoftmaxTest, IsTheLogOfTheSoftmax) {
  const float z[3] = {1.5f, -2.f, 0.25f};
  double p[3], lp[3];
  Softmax(z, p);
  LogSoftmax(z, lp);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(lp[j], std::log(p[j]), 1e-12);
}

TEST(SampleCategoricalTest, TheDrawPicksTheBucketItFallsIn) {
  // probabilities 0.1, 0.2, 0.7: [0, 0.1) -> 0, [0.1, 0.3) -> 1, [0.3, 1) -> 2
  const float z[3] = {0.f, std::log(2.f), std::log(7.f)};
  const std::pair<double, int> cases[] = {{0.0, 0}, {0.05, 0}, {0.0999, 0}, {0.1001, 1}, {0.2999, 1},
                                          {0.3001, 2}, {0.9, 2}, {0.999999, 2}};
  double lp[3];
  LogSoftmax(z, lp);
  for (const auto& [u, bucket] : cases) {
    const CategoricalSample s = SampleCategorical(z, u);
    EXPECT_EQ(s.index, bucket) << u;
    EXPECT_EQ(s.log_prob, lp[bucket]) << u;
  }
  // a draw of 1 (outside [0, 1)) still lands in the last bucket
  EXPECT_EQ(SampleCategorical(z, 1.0).index, 2);
}

TEST(SampleCategoricalTest, ASureCategoryIsAlwaysDrawn) {
  // the others' buckets are [0, e^-250) and [1 - e^-250, 1): no draw of a
  // generator's resolution lands in them (but u = 0 exactly picks the first)
  const float z[3] = {-200.f, 50.f, -200.f};
  for (const double u : {1e-12, 0.5, 0.999999}) EXPECT_EQ(SampleCategorical(z, u).index, 1) << u;
  EXPECT_NEAR(SampleCategorical(z, 0.5).log_prob, 0.0, 1e-12);
}

}  // namespace
}  // namespace colonsim
