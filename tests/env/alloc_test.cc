// The env's hot path: malloc, calloc and realloc are interposed for this
// test binary and counted around Reset and Step. A step allocates nothing of
// its own, also when it rebuilds the physics patch (every
// wall.patch_recentre_mm of travel): all it allocates is what Mesa's llvmpipe
// allocates to upload the wall and draw it (its scene bins), measured here
// on a second renderer uploading and drawing the same view. (Bullet's
// per-substep scratch arrays come from the physics module's recycling pool;
// tests/physics/alloc_test.cc counts the physics alone.) After a first
// episode, Reset reuses the physics world and allocates only its first
// view's draw.
#include <gtest/gtest.h>

#include "../common/malloc_counter.h"

#include <atomic>
#include <cstdlib>

#include "colonsim/env/colon_env.h"
#include "colonsim/geometry/generator.h"
#include "colonsim/render/renderer.h"


namespace colonsim::env {
namespace {

constexpr int kSteps = 150;

TEST(EnvAllocTest, StepsDoNotAllocateOfTheirOwn) {
  auto model = std::make_shared<const geometry::ColonModel>(
      geometry::GenerateColon(geometry::NamedColonParams(0), "C0"));
  const EnvConfig config;
  ColonEnv env(model, config);
  // inserted by hand (whether or not the lumen is seen), far enough to cross
  // patch rebuilds
  auto drive = [](int k) { return Action{0.2 * (k % 3 - 1), 0, 0, Action::Insertion::kPush}; };
  // warm-up episode: the renderer's and detector's buffers, Bullet's scratch
  // blocks of each patch size met
  env.Reset(1);
  for (int k = 0; k < kSteps; ++k) env.Step(drive(k));
  env.Reset(1);
  render::Renderer driver(model->mesh, model->vertex_arc_mm, 128, 128, config.camera);
  driver.Render(env.info().tip);
  const double start_arc = env.info().arc_mm;
  long steps = 0, draws = 0;
  for (int k = 0; k < kSteps; ++k) {
    long before = testing::AllocCount();
    env.Step(drive(k));
    steps += testing::AllocCount() - before;
    // the step's upload of the wall and its draw, done alone
    before = testing::AllocCount();
    driver.UpdateVertices(model->mesh.vertices_mm);
    driver.Render(env.info().tip);
    draws += testing::AllocCount() - before;
  }
  const double travel = env.info().arc_mm - start_arc;
  std::printf("allocations in %d steps (%.0f mm): %ld, in their uploads and draws alone: %ld\n",
              kSteps, travel, steps, draws);
  ASSERT_GT(travel, 2 * config.physics.wall.patch_recentre_mm) << "no patch rebuild crossed";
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
  driver.Render(env.info().tip);
  for (uint64_t seed = 2; seed < 6; ++seed) {
    long before = testing::AllocCount();
    env.Reset(seed);
    const long reset = testing::AllocCount() - before;
    // the same first view (the wall at rest) uploaded and drawn alone, as
    // Reset does
    before = testing::AllocCount();
    driver.UpdateVertices(model->mesh.vertices_mm);
    driver.Render(env.info().tip);
    const long draw = testing::AllocCount() - before;
    std::printf("seed %d: allocations in Reset %ld, in its view drawn alone %ld\n",
                static_cast<int>(seed), reset, draw);
    EXPECT_LE(reset, draw) << "seed " << seed;
    for (int k = 0; k < 30; ++k) env.Step(Action{0, k % 3 - 1.0, 1});
  }
}

}  // namespace
}  // namespace colonsim::env
