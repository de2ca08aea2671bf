// The physics world's heap use: malloc, calloc and realloc are interposed
// for this binary (no renderer here, so every call counted is the world's or
// Bullet's). After one warm-up episode the world reuses its Bullet world,
// soft body and buffers, and Bullet's own per-substep scratch arrays
// (btSoftBody::applyClusters) come back from the recycling pool
// (src/physics/bullet_pool.h): neither a Reset nor a step, with or without a
// patch rebuild, allocates.
#include <gtest/gtest.h>

#include "../common/malloc_counter.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "colonsim/geometry/generator.h"
#include "colonsim/physics/world.h"
#include "tube_model.h"

namespace colonsim::physics {
namespace {

constexpr double kDt = 1.0 / 30.0;
using colonsim::testing::AllocCount;

// insertion on with a slow weave: the capsule travels, the patch follows
TipCommand Drive(int k) {
  TipCommand c;
  c.insertion_mm_s = 20;
  c.yaw_rad_s = 0.2 * ((k / 15) % 3 - 1);
  return c;
}

struct StepCounts {
  std::vector<long> plain;    // allocations of each step without a patch rebuild
  std::vector<long> rebuild;  // and of each step with one
};

StepCounts CountSteps(World& w, int steps) {
  StepCounts c;
  c.plain.reserve(steps);
  c.rebuild.reserve(steps);
  for (int k = 0; k < steps; ++k) {
    const long rebuilds = w.patch_rebuilds();
    const TipCommand cmd = Drive(k);
    const long before = AllocCount();
    w.Step(cmd, kDt);
    const long n = AllocCount() - before;
    (w.patch_rebuilds() != rebuilds ? c.rebuild : c.plain).push_back(n);
  }
  return c;
}

long Max(const std::vector<long>& v) {
  return v.empty() ? -1 : *std::max_element(v.begin(), v.end());
}
long Min(const std::vector<long>& v) {
  return v.empty() ? -1 : *std::min_element(v.begin(), v.end());
}

geometry::ColonModel C0() { return geometry::GenerateColon(geometry::NamedColonParams(0), "C0"); }

TEST(PhysicsAllocTest, ResetAfterAWarmUpEpisodeDoesNotAllocate) {
  const geometry::ColonModel model = C0();
  World w(model, WorldConfig{});
  w.Reset(testing::PoseAtArc(model, 60));
  CountSteps(w, 300);  // warm-up: Bullet's solver and island arrays grow on first use
  long worst = 0;
  // the first Reset of each place rebuilds the patch there (other nodes, links, triangles)
  for (double arc : {60.0, 450.0, 900.0, 60.0}) {
    const geometry::Pose p = testing::PoseAtArc(model, arc);
    const long before = AllocCount();
    w.Reset(p);
    worst = std::max(worst, AllocCount() - before);
    CountSteps(w, 40);
  }
  std::printf("allocations in one Reset after a warm-up episode: at most %ld\n", worst);
  EXPECT_EQ(worst, 0);
}

TEST(PhysicsAllocTest, StepsAfterAWarmUpEpisodeDoNotAllocate) {
  const geometry::ColonModel model = C0();
  World w(model, WorldConfig{});
  const geometry::Pose start = testing::PoseAtArc(model, 60);
  w.Reset(start);
  CountSteps(w, 300);
  w.Reset(start);
  const StepCounts c = CountSteps(w, 300);
  std::printf("%zu steps without a rebuild: %ld..%ld allocations; %zu with one: %ld..%ld\n",
              c.plain.size(), Min(c.plain), Max(c.plain), c.rebuild.size(), Min(c.rebuild),
              Max(c.rebuild));
  ASSERT_GE(c.rebuild.size(), 5u) << "the drive must cross several rebuilds";
  ASSERT_FALSE(c.plain.empty());
  // without the pool Bullet allocates 16 blocks in every step (2 per
  // applyClusters call, 2 calls per substep, 4 substeps)
  EXPECT_EQ(Max(c.plain), 0);
  EXPECT_EQ(Max(c.rebuild), 0);
}

}  // namespace
}  // namespace colonsim::physics
