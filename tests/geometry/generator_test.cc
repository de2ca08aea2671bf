#include "colonsim/geometry/generator.h"

#include <gtest/gtest.h>

#include "colonsim/common/error.h"
#include "colonsim/geometry/stats.h"

namespace colonsim::geometry {
namespace {

TEST(GeneratorTest, NamedModelsRiseInComplexity) {
  double last_len = 0;
  int last_bends = 0;
  for (int k = 0; k < 4; ++k) {
    const ColonModel m = GenerateColon(NamedColonParams(k), "C" + std::to_string(k));
    const ColonStats s = ComputeStats(m);
    EXPECT_TRUE(s.closed) << m.name;
    EXPECT_GT(s.centerline_mm, last_len) << m.name;
    EXPECT_GT(s.acute_bends, last_bends) << m.name;
    // real colons: 1.0-1.5 m, a few acute bends, ~5 cm average diameter
    EXPECT_GT(s.centerline_mm, 1000);
    EXPECT_LT(s.centerline_mm, 1650);
    EXPECT_GE(s.acute_bends, 2);
    EXPECT_NEAR(s.radius_median_mm, 24, 4);
    EXPECT_EQ(m.landmarks.size(), 8u);
    EXPECT_EQ(m.landmarks.front().name, "rectum");
    EXPECT_EQ(m.landmarks.back().name, "caecum");
    last_len = s.centerline_mm;
    last_bends = s.acute_bends;
  }
}

TEST(GeneratorTest, SameSeedSameColonOtherSeedOtherColon) {
  GeneratorParams p;
  p.complexity = 0.5;
  p.seed = 7;
  const ColonModel a = GenerateColon(p, "a"), b = GenerateColon(p, "b");
  ASSERT_EQ(a.mesh.vertices_mm.size(), b.mesh.vertices_mm.size());
  for (size_t i = 0; i < a.mesh.vertices_mm.size(); ++i)
    ASSERT_EQ(a.mesh.vertices_mm[i], b.mesh.vertices_mm[i]);
  p.seed = 8;
  const ColonModel c = GenerateColon(p, "c");
  EXPECT_NE(a.centerline.length_mm(), c.centerline.length_mm());
}

TEST(GeneratorTest, CaecumWiderThanSigmoid) {
  const ColonModel m = GenerateColon(NamedColonParams(0), "C0");
  double sigmoid = 0, caecum = 0;
  for (const auto& l : m.landmarks) {
    if (l.name == "sigmoid") sigmoid = m.RestRadiusAt(l.arc_mm + 60);
    if (l.name == "caecum") caecum = m.RestRadiusAt(l.arc_mm + 30);
  }
  EXPECT_GT(caecum, sigmoid + 5);
}

TEST(GeneratorTest, RejectsOutOfRangeComplexity) {
  GeneratorParams p;
  p.complexity = 3;
  EXPECT_THROW(GenerateColon(p, "x"), colonsim::Error);
}

}  // namespace
}  // namespace colonsim::geometry
