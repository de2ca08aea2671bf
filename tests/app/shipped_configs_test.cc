// Every shipped YAML in configs/ against the structs it configures. A file
// that documents the defaults (env.yaml, world.yaml, camera.yaml, lumen.yaml)
// must parse to exactly the default-constructed structs; a file that sets
// other values on purpose (the authors' variant, the training runs) must
// parse to the defaults with just those values changed. Each comparison is
// the struct's defaulted operator==, so it covers every field, including
// ones added later; every key in the file must be read (CheckAllUsed).
#include <gtest/gtest.h>

#include <string>

#include "colonsim/common/config.h"
#include "colonsim/common/error.h"
#include "colonsim/control/controller.h"
#include "colonsim/control/supervisor.h"
#include "colonsim/env/env_config.h"
#include "colonsim/geometry/io.h"
#include "colonsim/nn/net_config.h"
#include "colonsim/physics/world_config.h"
#include "colonsim/render/camera_config.h"
#include "colonsim/rl/ppo_config.h"
#include "colonsim/vision/lumen.h"

namespace colonsim {
namespace {

std::string Shipped(const std::string& name) { return std::string(COLONSIM_ROOT) + "/configs/" + name; }

// each part of an EnvConfig on its own, so a failure names the part
void ExpectEnvEq(const env::EnvConfig& got, const env::EnvConfig& want) {
  EXPECT_TRUE(got.reward == want.reward) << "reward section";
  EXPECT_TRUE(got.physics.capsule == want.physics.capsule) << "physics.capsule";
  EXPECT_TRUE(got.physics.drive == want.physics.drive) << "physics.drive";
  EXPECT_TRUE(got.physics.wall == want.physics.wall) << "physics.wall";
  EXPECT_TRUE(got.physics.guard == want.physics.guard) << "physics.guard";
  EXPECT_EQ(got.physics.substeps, want.physics.substeps);
  EXPECT_TRUE(got.camera == want.camera) << "camera section";
  EXPECT_TRUE(got.lumen == want.lumen) << "lumen section";
  EXPECT_TRUE(got == want) << "env section";
}

TEST(ShippedConfigsTest, EnvYamlIsTheDefaults) {
  const Config root = Config::LoadFile(Shipped("env.yaml"));
  ExpectEnvEq(env::FromConfig(root), env::EnvConfig{});
  EXPECT_TRUE(control::RuleBasedFromConfig(root.Section("rule_based")) == control::RuleBasedConfig{});
  EXPECT_TRUE(control::OracleFromConfig(root.Section("oracle")) == control::OracleConfig{});
  EXPECT_TRUE(control::PolicyFromConfig(root.Section("policy")) == control::PolicyConfig{});
  EXPECT_TRUE(control::SupervisionFromConfig(root.Section("supervision")) == control::SupervisionConfig{});
  EXPECT_TRUE(geometry::FromConfig(root.Section("colon")) == geometry::LoadOptions{});
  root.CheckAllUsed();
}

TEST(ShippedConfigsTest, WorldYamlIsTheDefaults) {
  const Config c = Config::LoadFile(Shipped("world.yaml"));
  const physics::WorldConfig w = physics::FromConfig(c);
  c.CheckAllUsed();
  const physics::WorldConfig d;
  EXPECT_TRUE(w.capsule == d.capsule);
  EXPECT_TRUE(w.drive == d.drive);
  EXPECT_TRUE(w.wall == d.wall);
  EXPECT_TRUE(w.guard == d.guard);
  EXPECT_TRUE(w == d);
}

TEST(ShippedConfigsTest, CameraYamlIsTheDefaults) {
  const Config c = Config::LoadFile(Shipped("camera.yaml"));
  EXPECT_TRUE(render::FromConfig(c) == render::CameraConfig{});
  c.CheckAllUsed();
}

TEST(ShippedConfigsTest, LumenYamlIsTheDefaults) {
  const Config c = Config::LoadFile(Shipped("lumen.yaml"));
  EXPECT_TRUE(vision::FromConfig(c) == vision::LumenConfig{});
  c.CheckAllUsed();
}

// the authors' released code: 84 px and their reward scale, the rest the paper's
TEST(ShippedConfigsTest, AuthorsYamlIsTheDefaultsWithTheAuthorsValues) {
  const Config root = Config::LoadFile(Shipped("authors.yaml"));
  env::EnvConfig want;
  want.image_size = 84;
  want.reward.centring_scale = 3;
  want.reward.lost_reward = -3;
  want.reward.caecum_reward = 5000;
  want.reward.back_at_start_reward = 0;
  ExpectEnvEq(env::FromConfig(root), want);
  root.CheckAllUsed();
}

// -------------------------------------------------------------- training runs

rl::TrainConfig LoadRun(const std::string& name) {
  rl::TrainConfig t = rl::LoadTrainConfig(Shipped(name));
  EXPECT_TRUE(t.net == nn::NetConfig{}) << name << ": net section";
  return t;
}

rl::Stage NamedStage(const std::string& colon, int64_t steps) {
  rl::Stage s;
  s.name = colon;
  s.colons = {colon};
  s.steps = steps;
  return s;
}

// a stage of 32 generated colons from seed 1000 in the complexity range [lo, hi]
rl::Stage GeneratedStage(double complexity_lo, double complexity_hi, int64_t steps) {
  rl::Stage s;
  s.name = "generated";
  s.generated = 32;
  s.generated_seed0 = 1000;
  s.complexity_lo = complexity_lo;
  s.complexity_hi = complexity_hi;
  s.steps = steps;
  return s;
}

// the curricula's training aids (ours): random starts, an end on turning
// back, a reward for progress
env::EnvConfig ProgressEnv() {
  env::EnvConfig e;
  e.random_start_fraction = 0.8;
  e.reversal_end_mm = 50;
  e.reward.progress_reward_per_mm = 1.0;
  return e;
}

// the paper's agent: PPO defaults, the checkpoint at 1M kept to branch off
TEST(ShippedConfigsTest, DvcC0Yaml) {
  for (const std::string name : {"dvc_c0.yaml", "dvc_c0_progress.yaml"}) {
    SCOPED_TRACE(name);
    const rl::TrainConfig t = LoadRun(name);
    rl::PpoConfig ppo;
    ppo.keep_checkpoint_every_steps = 500000;
    EXPECT_TRUE(t.ppo == ppo);
    ExpectEnvEq(t.env, name == "dvc_c0.yaml" ? env::EnvConfig{} : ProgressEnv());
    ASSERT_EQ(t.stages.size(), 1u);
    EXPECT_TRUE(t.stages[0] == NamedStage("C0", 1500000));
  }
}

// 1M steps on C0, then 500k on C1 (the paper's curriculum)
TEST(ShippedConfigsTest, DvcC0C1Yaml) {
  for (const std::string name : {"dvc_c0_c1.yaml", "dvc_c0_c1_progress.yaml", "dvc_c0_c1_generated.yaml"}) {
    SCOPED_TRACE(name);
    const rl::TrainConfig t = LoadRun(name);
    rl::PpoConfig ppo;
    if (name == "dvc_c0_c1.yaml") ppo.keep_checkpoint_every_steps = 500000;
    EXPECT_TRUE(t.ppo == ppo);
    ExpectEnvEq(t.env, name == "dvc_c0_c1.yaml" ? env::EnvConfig{} : ProgressEnv());
    ASSERT_GE(t.stages.size(), 2u);
    EXPECT_TRUE(t.stages[0] == NamedStage("C0", 1000000));
    EXPECT_TRUE(t.stages[1] == NamedStage("C1", 500000));
    if (name != "dvc_c0_c1_generated.yaml") {
      EXPECT_EQ(t.stages.size(), 2u);
      continue;
    }
    ASSERT_EQ(t.stages.size(), 3u);
    EXPECT_TRUE(t.stages[2] == GeneratedStage(0.3, 1.2, 500000));
  }
}

// beyond the paper: generated colons only, the paper's budget
TEST(ShippedConfigsTest, DvcGeneratedYaml) {
  const rl::TrainConfig t = LoadRun("dvc_generated.yaml");
  EXPECT_TRUE(t.ppo == rl::PpoConfig{});
  ExpectEnvEq(t.env, env::EnvConfig{});
  ASSERT_EQ(t.stages.size(), 1u);
  EXPECT_TRUE(t.stages[0] == GeneratedStage(0.0, 1.0, 1500000));
}

// DVC_gen: from the progress curriculum's policy, 64 realistic colons with
// every appearance, tissue and start range of domain randomisation on
TEST(ShippedConfigsTest, DvcGenYaml) {
  const rl::TrainConfig t = LoadRun("dvc_gen.yaml");
  rl::PpoConfig ppo;
  ppo.init_policy = "assets/policies/dvc_c0_c1_progress.ckpt";
  ppo.teacher_coef = 1.0;
  ppo.teacher_until = 0.5;
  EXPECT_TRUE(t.ppo == ppo);
  env::EnvConfig e = ProgressEnv();
  e.reward.back_at_start_reward = -100;
  e.insertion_needs_lumen = false;
  env::RandomizationConfig& r = e.randomization;
  r.mucosa_colour = 0.2, r.texture = 0.3, r.light_power = 0.4, r.light_falloff = 0.3, r.specular = 0.5;
  r.exposure = 0.3, r.blur_deg_max = 0.5, r.noise_levels_max = 6;
  r.wall_stiffness = 0.5, r.wall_damping = 0.5, r.friction_max = 0.3, r.start_arc_mm = 30, r.start_tilt_deg = 10;
  ExpectEnvEq(t.env, e);
  // the evaluation config randomises as DVC_gen trains, the rest the paper's task
  env::EnvConfig randomized;
  randomized.randomization = r;
  ExpectEnvEq(env::FromConfig(Config::LoadFile(Shipped("randomized.yaml"))), randomized);
  // and its task, the tip always advancing
  randomized.insertion_needs_lumen = false;
  ExpectEnvEq(env::FromConfig(Config::LoadFile(Shipped("randomized_advancing.yaml"))), randomized);
  EXPECT_TRUE(t.teacher == control::OracleConfig{});
  ASSERT_EQ(t.stages.size(), 1u);
  rl::Stage realistic;
  realistic.name = "realistic";
  realistic.generated = 64;
  realistic.family = "realistic";
  realistic.generated_seed0 = 2000;
  realistic.steps = 5500000;
  EXPECT_TRUE(t.stages[0] == realistic);
}

// DVC_gen's branch onto the collapsed stretches: dvc_gen.yaml with the
// teacher again from 4.0M to 4.75M of its 5.5M steps, and no init_policy
// (it starts --from DVC_gen)
TEST(ShippedConfigsTest, DvcGenCollapsedYaml) {
  const rl::TrainConfig gen = LoadRun("dvc_gen.yaml"), t = LoadRun("dvc_gen_collapsed.yaml");
  rl::PpoConfig ppo = gen.ppo;
  ppo.init_policy.clear();
  ppo.teacher_from = 0.7272727;
  ppo.teacher_until = 1.0;
  ppo.teacher_blind_only = true;
  EXPECT_TRUE(t.ppo == ppo);
  EXPECT_NEAR(t.ppo.teacher_from * 5.5e6, 4.0e6, 1);
  ExpectEnvEq(t.env, gen.env);
  EXPECT_TRUE(t.teacher == gen.teacher);
  ASSERT_EQ(t.stages.size(), 1u);
  EXPECT_TRUE(t.stages[0] == gen.stages[0]);
}

// DVC_gen with automatic light control is DVC_gen with the light dimmed at
// the wall, nothing else
TEST(ShippedConfigsTest, DvcGenLightYaml) {
  const rl::TrainConfig gen = LoadRun("dvc_gen.yaml"), t = LoadRun("dvc_gen_light.yaml");
  EXPECT_TRUE(t.ppo == gen.ppo);
  env::EnvConfig want = gen.env;
  want.camera.auto_light_level = 0.8;
  ExpectEnvEq(t.env, want);
  EXPECT_TRUE(t.teacher == gen.teacher);
  ASSERT_EQ(t.stages.size(), 1u);
  EXPECT_TRUE(t.stages[0] == gen.stages[0]);
}

// seeds and step counts are integers: a fraction or an exponent is refused,
// not rounded, and the largest values in range are read exactly
TEST(ShippedConfigsTest, SeedsAndStepsAreReadAsIntegers) {
  const rl::TrainConfig t = rl::FromConfig(Config::LoadString(
      "ppo:\n  seed: 1000000000000000\n  checkpoint_every_steps: 999999999999\n"
      "stages:\n  - colons: C0\n    steps: 1000000000000\n    generated_seed0: 0\n",
      "t"));
  EXPECT_EQ(t.ppo.seed, 1000000000000000u);
  EXPECT_EQ(t.ppo.checkpoint_every_steps, 999999999999);
  EXPECT_EQ(t.stages[0].steps, 1000000000000);
  EXPECT_EQ(t.stages[0].generated_seed0, 0u);
  for (const std::string bad : {"ppo:\n  seed: 2.5\n", "ppo:\n  seed: -1\n", "ppo:\n  seed: 1e3\n",
                                "ppo:\n  checkpoint_every_steps: 1.5e5\n",
                                "ppo:\n  keep_checkpoint_every_steps: 500000.5\n"}) {
    SCOPED_TRACE(bad);
    EXPECT_THROW(rl::FromConfig(Config::LoadString(bad + "stages:\n  - colons: C0\n", "t")), Error);
  }
  EXPECT_THROW(rl::FromConfig(Config::LoadString("stages:\n  - colons: C0\n    steps: 1.5e6\n", "t")), Error);
}

}  // namespace
}  // namespace colonsim
