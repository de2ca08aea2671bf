// PPO's settings and a training run's stages. Defaults are the paper's where
// it gives them, ML-Agents' (release of the authors' code) where it does not.
#ifndef COLONSIM_RL_PPO_CONFIG_H_
#define COLONSIM_RL_PPO_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "colonsim/common/config.h"
#include "colonsim/control/controller.h"
#include "colonsim/env/env_config.h"
#include "colonsim/nn/net_config.h"

namespace colonsim::rl {

enum class Schedule { kConstant, kLinear };

struct PpoConfig {
  // ------------------------------- collection --------------------------------
  int num_envs = 4;              // envs stepped together (ours: 2 per core)
  int threads = 2;               // threads of the one pool that steps the envs and runs the network and Adam (ours: one per core)
  int time_horizon = 64;         // steps per env per update = the sequence cut (ML-Agents time_horizon)
  // --------------------------------- update ----------------------------------
  int sequence_length = 64;      // LSTM backward-through-time window (ML-Agents default)
  int minibatch_size = 64;       // samples per gradient step (paper: batch size 64)
  int epochs = 4;                // passes over the buffer per update (paper)
  double gamma = 0.99;           // discount (paper)
  double gae_lambda = 0.95;      // GAE lambda (ML-Agents default)
  double clip_epsilon = 0.2;     // ratio clip, also the value clip (paper; ML-Agents clips the value by epsilon)
  double learning_rate = 3e-4;   // Adam step (paper)
  double entropy_coef = 0.01;    // beta (paper)
  double value_coef = 0.5;       // loss = policy + 0.5 value - beta entropy (ML-Agents)
  double max_grad_norm = 0.5;    // global gradient-norm clip (ours, as CleanRL)
  Schedule lr_schedule = Schedule::kLinear;       // ML-Agents learning_rate_schedule default
  Schedule entropy_schedule = Schedule::kLinear;  // ML-Agents beta_schedule = lr schedule
  Schedule clip_schedule = Schedule::kLinear;     // ML-Agents epsilon_schedule = lr schedule
  bool normalize_advantages = true;  // over the update buffer (ML-Agents)
  // kickstarting (Schmitt et al. 2018): the loss also pulls the policy towards
  // the privileged oracle's rotations in the states the policy itself reaches
  double teacher_coef = 0.0;     // weight of the cross-entropy to the oracle's actions; 0: off, the paper's PPO (ours)
  double teacher_from = 0.0;     // share of the run where the teacher term starts at teacher_coef, 0 before: a branch taught anew (ours)
  double teacher_until = 1.0;    // share of the run where that weight, falling linearly, reaches 0 (ours)
  bool teacher_blind_only = false;  // teaches only in steps whose frame shows the detector no lumen, leaving the policy's own steering where it sees the way (ours)
  // ------------------------------ run control --------------------------------
  int64_t checkpoint_every_steps = 100000;  // env steps between checkpoints (ours)
  int64_t keep_checkpoint_every_steps = 0;  // also keep the first checkpoint past each multiple; 0: latest only (ours)
  uint64_t seed = 1;             // run seed (ours)
  std::string init_policy;       // a new run starts from this policy checkpoint's weights (fine-tuning; Adam fresh); empty: random weights (ours)

  int buffer_size() const { return num_envs * time_horizon; }
  bool operator==(const PpoConfig&) const = default;
};

// a part of a curriculum: which colons, for how many env steps
struct Stage {
  std::string name;
  int64_t steps = 1500000;             // env steps in this stage (paper: 1.5M in all)
  std::vector<std::string> colons;     // named or paths; envs cycle through them
  // or a distribution of generated colons (ours): `generated` colons drawn
  // with seeds seed0.., of the paper's family (complexities uniform in
  // [lo, hi], as C0-C3) or the realistic one (geometry::GenerateRealisticColon)
  int generated = 0;
  std::string family = "paper";
  uint64_t generated_seed0 = 1000;
  double complexity_lo = 0.0, complexity_hi = 0.0;  // complexity_hi absent: complexity_lo
  bool operator==(const Stage&) const = default;
};

struct TrainConfig {
  PpoConfig ppo;
  nn::NetConfig net;
  env::EnvConfig env;
  control::OracleConfig teacher;  // the oracle section: the teacher of ppo.teacher_coef
  std::vector<Stage> stages;
  std::string yaml;  // the config file's text, copied into the run folder
  bool operator==(const TrainConfig&) const = default;
};

// reads a run config's root: ppo, net, stages and the env sections; every key checked
TrainConfig FromConfig(const Config& root);
TrainConfig LoadTrainConfig(const std::string& path);

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_PPO_CONFIG_H_
