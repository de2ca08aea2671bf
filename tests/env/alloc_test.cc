// The env's hot path: malloc, calloc and realloc are interposed for this
// test binary and counted around Reset and Step. Between two rebuilds of the
// physics patch (every wall.patch_recentre_mm of travel) a step mallocs
// nothing of its own: all it mallocs is what Mesa's llvmpipe allocates inside
// a draw (its scene bins), measured here on a second renderer drawing the
// same view. (Bullet callocs 4 scratch arrays per substep in
// btSoftBody::applyClusters, also without clusters; tests/physics/alloc_test.cc
// counts them.) After a first episode, Reset reuses the physics world and
// allocates only its first view's draw.
#include <gtest/gtest.h>

#include "../common/malloc_counter.h"

#include <atomic>
#include <cstdlib>

#include "colonsim/env/colon_env.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/render/renderer.h"


namespace colonsim::env {
namespace {

TEST(EnvAllocTest, StepsBetweenPatchRebuildsDoNotAllocate) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  ColonEnv env(model, EnvConfig{});
  env.Reset(1);
  // warm-up: first frames create the renderer's and detector's buffers
  for (int k = 0; k < 5; ++k) env.Step(Action{0, 1, 0});
  render::Renderer driver(model->mesh, model->vertex_arc_mm, 128, 128, EnvConfig{}.camera);
  driver.Render(env.info().tip, env.info().arc_mm);
  // 30 steps at 10 mm/s are 10 mm: inside one patch (rebuilt every 20 mm)
  long steps = 0, draws = 0;
  for (int k = 0; k < 30; ++k) {
    long before = testing::MallocCount();
    env.Step(Action{k % 3 - 1.0, 0, 1});
    steps += testing::MallocCount() - before;
    before = testing::MallocCount();
    driver.Render(env.info().tip, env.info().arc_mm);
    draws += testing::MallocCount() - before;
  }
  std::printf("mallocs in 30 steps: %ld, in 30 draws alone: %ld\n", steps, draws);
  EXPECT_LE(steps, draws);
}

TEST(EnvAllocTest, ResetAfterAnEpisodeAllocatesOnlyItsDraw) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  ColonEnv env(model, EnvConfig{});
  env.Reset(1);
  // a first episode, long enough for several patch rebuilds
  for (int k = 0; k < 120; ++k) env.Step(Action{k % 3 - 1.0, 0, 1});
  render::Renderer driver(model->mesh, model->vertex_arc_mm, 128, 128, EnvConfig{}.camera);
  driver.Render(env.info().tip, env.info().arc_mm);
  for (uint64_t seed = 2; seed < 6; ++seed) {
    long before = testing::AllocCount();
    env.Reset(seed);
    const long reset = testing::AllocCount() - before;
    // the same first view (the wall at rest) uploaded and drawn alone, as
    // Reset does
    before = testing::AllocCount();
    driver.UpdateVertices(model->mesh.vertices_mm);
    driver.Render(env.info().tip, env.info().arc_mm);
    const long draw = testing::AllocCount() - before;
    std::printf("seed %d: allocations in Reset %ld, in its view drawn alone %ld\n",
                static_cast<int>(seed), reset, draw);
    EXPECT_LE(reset, draw) << "seed " << seed;
    for (int k = 0; k < 30; ++k) env.Step(Action{0, k % 3 - 1.0, 1});
  }
}

}  // namespace
}  // namespace colonsim::env
