// colonsim bench world --colon NAME|PATH [--steps N]
// colonsim bench env --colon NAME [--threads T] [--envs N] [--steps N]
// Speed goals are met here, not in unit tests: each prints `key: value` lines.
#include <chrono>
#include <cstdio>
#include <random>

#include "colonsim/app/commands.h"
#include "colonsim/app/evaluation.h"
#include "colonsim/common/thread_pool.h"
#include "colonsim/control/controller.h"
#include "colonsim/env/vec_env.h"
#include "colonsim/geometry/io.h"
#include "colonsim/physics/world.h"
#include "colonsim/render/renderer.h"
#include "colonsim/render/view.h"
#include "colonsim/vision/lumen.h"

namespace colonsim::app {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

Config LoadOrDefault(const std::string& path) { return path.empty() ? Config() : Config::LoadFile(path); }

struct BenchArgs {
  std::string colon = "C1", config;
  int steps = 2000, threads = 1, envs = 0;
};

// bench world: one world, its 128 px render and the detector, stepped in turn
void BenchWorld(const BenchArgs& a) {
  const Config root = LoadOrDefault(a.config);
  const auto model = geometry::LoadNamedColon(a.colon, "", geometry::FromConfig(root.Section("colon")));
  const auto env_config = env::FromConfig(root);
  ReadWholeConfig(root);
  root.CheckAllUsed();
  physics::World world(model, env_config.physics);
  render::Renderer r128(model.mesh, model.vertex_arc_mm, 128, 128, env_config.camera);
  render::Renderer r1024(model.mesh, model.vertex_arc_mm, 1024, 1024, env_config.camera);
  vision::LumenDetector detector(env_config.lumen);
  control::RuleBasedController driver(control::RuleBasedConfig{});
  world.Reset(render::CenterlineView(model.centerline, env_config.start_arc_mm));
  // driven by the rule-based baseline with insertion always on: realistic
  // motion along the lumen and into its bends
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> jitter(-1, 1);
  double physics_ms = 0, render_ms = 0, big_ms = 0, detect_ms = 0;
  int big_frames = 0, hint = 0;
  vision::Lumen lumen;
  r128.UpdateVertices(world.surface_vertices_mm());
  const Image* frame = &r128.Render(world.tip());
  const double dt = env_config.dt_s(), rate = env_config.rotation_deg_s * M_PI / 180;
  for (int k = 0; k < a.steps; ++k) {
    env::Action act = driver.Act(*frame, lumen);
    physics::TipCommand cmd;
    cmd.pitch_rad_s = -rate * (lumen.detected ? act.pitch : jitter(rng));
    cmd.yaw_rad_s = rate * (lumen.detected ? act.yaw : jitter(rng));
    cmd.insertion_mm_s = env_config.insertion_mm_s;
    const auto t0 = Clock::now();
    world.Step(cmd, dt);
    const auto t1 = Clock::now();
    r128.UpdateVertices(world.surface_vertices_mm());
    frame = &r128.Render(world.tip());
    const auto t2 = Clock::now();
    lumen = detector.Detect(*frame);
    const auto t3 = Clock::now();
    physics_ms += Ms(t0, t1);
    render_ms += Ms(t1, t2);
    detect_ms += Ms(t2, t3);
    hint = model.centerline.ProjectNear(world.tip().position_mm, hint, 40).segment;  // tracked along loops
    if (k % 20 == 0) {
      const auto b0 = Clock::now();
      r1024.UpdateVertices(world.surface_vertices_mm());
      r1024.Render(world.tip());
      big_ms += Ms(b0, Clock::now());
      ++big_frames;
    }
  }
  const double n = a.steps;
  const double step_ms = (physics_ms + render_ms + detect_ms) / n;
  std::printf("colon: %s\nsteps: %d\n", model.name.c_str(), a.steps);
  std::printf("patch_nodes: %d\nsubsteps: %d\n", world.patch_nodes(), env_config.physics.substeps);
  std::printf("physics_ms: %.3f\nrender128_ms: %.3f\nrender1024_ms: %.3f\ndetect_ms: %.4f\n", physics_ms / n,
              render_ms / n, big_ms / std::max(1, big_frames), detect_ms / n);
  std::printf("world_step_ms: %.3f\nworld_steps_per_s: %.1f\n", step_ms, 1000.0 / step_ms);
  std::printf("progress: %.3f\nperforations: %d\nescapes: %d\nmax_wall_mm: %.1f\n",
              model.centerline.ProjectNear(world.tip().position_mm, hint, 40).arc_mm / model.centerline.length_mm(),
              world.wall().perforations, world.wall().escapes, world.wall().max_displacement_mm);
}

// bench env: the vectorised env under random actions
void BenchEnv(const BenchArgs& a) {
  const Config root = LoadOrDefault(a.config);
  const auto model = std::make_shared<const geometry::ColonModel>(
      geometry::LoadNamedColon(a.colon, "", geometry::FromConfig(root.Section("colon"))));
  const auto env_config = env::FromConfig(root);
  ReadWholeConfig(root);
  root.CheckAllUsed();
  const int envs = a.envs > 0 ? a.envs : 2 * a.threads;
  ThreadPool pool(a.threads);
  env::VecEnv vec({model}, env_config, envs, pool, 1);
  vec.Reset();
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> d(-1, 1);
  std::vector<env::Action> actions(envs);
  const auto t0 = Clock::now();
  for (int k = 0; k < a.steps; ++k) {
    for (auto& act : actions) act = {double(d(rng)), double(d(rng)), double(d(rng))};
    vec.Step(actions);
  }
  const double s = Ms(t0, Clock::now()) / 1000;
  std::printf("colon: %s\nthreads: %d\nenvs: %d\nsteps: %d\n", model->name.c_str(), a.threads, envs, a.steps);
  std::printf("env_steps_per_s: %.1f\n", a.steps * envs / s);
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks (key: value lines)");
  bench->require_subcommand(1);

  auto a = std::make_shared<BenchArgs>();
  auto* w = bench->add_subcommand("world", "Per-step cost of physics, renders and detection on one core");
  w->add_option("--colon", a->colon, "C0..C3 or a mesh path")->capture_default_str();
  w->add_option("--steps", a->steps, "control steps (1/30 s)")->check(CLI::Range(10, 1000000))->capture_default_str();
  w->add_option("--config", a->config, "YAML config (physics, camera, lumen sections)");
  w->callback([a] { BenchWorld(*a); });

  auto* e = bench->add_subcommand("env", "Vectorised env throughput (random actions)");
  e->add_option("--colon", a->colon, "C0..C3 or a mesh path")->capture_default_str();
  e->add_option("--threads", a->threads, "pool threads")->check(CLI::Range(1, 64))->capture_default_str();
  e->add_option("--envs", a->envs, "envs (default: 2 per thread)");
  e->add_option("--steps", a->steps, "steps per env")->check(CLI::Range(10, 1000000))->capture_default_str();
  e->add_option("--config", a->config, "YAML config");
  e->callback([a] { BenchEnv(*a); });
}

}  // namespace colonsim::app
