#include "colonsim/rl/ppo_config.h"

#include <sstream>

#include "colonsim/common/error.h"
#include "colonsim/common/fs.h"

namespace colonsim::rl {
namespace {

// bounds of the 64-bit keys: step counts and seeds
constexpr int64_t kMaxSteps = 1000000000000;  // 1e12 env steps
constexpr uint64_t kMaxSeed = 1000000000000000;  // 1e15

Schedule ReadSchedule(const Config& c, const std::string& key, Schedule fallback) {
  const std::string v = c.GetChoice(key, fallback == Schedule::kLinear ? "linear" : "constant",
                                    {"linear", "constant"});
  return v == "linear" ? Schedule::kLinear : Schedule::kConstant;
}

}  // namespace

TrainConfig FromConfig(const Config& root) {
  TrainConfig t;
  PpoConfig& p = t.ppo;
  const Config c = root.Section("ppo");
  p.num_envs = c.GetInt("num_envs", p.num_envs, 1, 256);
  p.threads = c.GetInt("threads", p.threads, 1, 64);
  p.time_horizon = c.GetInt("time_horizon", p.time_horizon, 1, 100000);
  p.sequence_length = c.GetInt("sequence_length", p.sequence_length, 1, 10000);
  p.minibatch_size = c.GetInt("minibatch_size", p.minibatch_size, 1, 1 << 20);
  p.epochs = c.GetInt("epochs", p.epochs, 1, 100);
  p.gamma = c.GetDouble("gamma", p.gamma, 0, 1);
  p.gae_lambda = c.GetDouble("gae_lambda", p.gae_lambda, 0, 1);
  p.clip_epsilon = c.GetDouble("clip_epsilon", p.clip_epsilon, 0, 1);
  p.learning_rate = c.GetDouble("learning_rate", p.learning_rate, 0, 1);
  p.entropy_coef = c.GetDouble("entropy_coef", p.entropy_coef, 0, 10);
  p.value_coef = c.GetDouble("value_coef", p.value_coef, 0, 100);
  p.max_grad_norm = c.GetDouble("max_grad_norm", p.max_grad_norm, 0, 1e6);
  p.teacher_coef = c.GetDouble("teacher_coef", p.teacher_coef, 0, 100);
  p.teacher_from = c.GetDouble("teacher_from", p.teacher_from, 0, 1);
  p.teacher_until = c.GetDouble("teacher_until", p.teacher_until, 1e-6, 1);
  p.teacher_blind_only = c.GetBool("teacher_blind_only", p.teacher_blind_only);
  p.lr_schedule = ReadSchedule(c, "lr_schedule", p.lr_schedule);
  p.entropy_schedule = ReadSchedule(c, "entropy_schedule", p.entropy_schedule);
  p.clip_schedule = ReadSchedule(c, "clip_schedule", p.clip_schedule);
  p.normalize_advantages = c.GetBool("normalize_advantages", p.normalize_advantages);
  p.checkpoint_every_steps = c.GetInt64("checkpoint_every_steps", p.checkpoint_every_steps, 1, kMaxSteps);
  p.keep_checkpoint_every_steps =
      c.GetInt64("keep_checkpoint_every_steps", p.keep_checkpoint_every_steps, 0, kMaxSteps);
  p.seed = c.GetUint64("seed", p.seed, 0, kMaxSeed);
  p.init_policy = c.GetString("init_policy", p.init_policy);
  const std::string where = c.where();
  if (p.teacher_until <= p.teacher_from)
    throw Error("config " + where + ": teacher_until (" + std::to_string(p.teacher_until) +
                ") must lie after teacher_from (" + std::to_string(p.teacher_from) +
                "); hint: both are shares of the run, the teacher's weight falls between them");
  if (p.time_horizon % p.sequence_length != 0)
    throw Error("config " + where + ": time_horizon must be a multiple of sequence_length (whole sequences)");
  if (p.minibatch_size % p.sequence_length != 0 || p.buffer_size() % p.minibatch_size != 0)
    throw Error("config " + where + ": minibatch_size must be a multiple of sequence_length and divide "
                "num_envs * time_horizon (minibatches are cut into whole sequences)");

  t.net = nn::FromConfig(root.Section("net"));
  t.teacher = control::OracleFromConfig(root.Section("oracle"));
  t.env = env::FromConfig(root);
  if (t.net.input_size != t.env.image_size)
    throw Error("config " + root.where() + ": net.input_size " + std::to_string(t.net.input_size) +
                " differs from env.image_size " + std::to_string(t.env.image_size) + " (make them equal)");

  for (const Config& s : root.List("stages")) {
    Stage st;
    st.name = s.GetString("name", "stage" + std::to_string(t.stages.size()));
    st.steps = s.GetInt64("steps", st.steps, 1, kMaxSteps);
    const std::string colons = s.GetString("colons", "");
    std::stringstream in(colons);
    for (std::string item; std::getline(in, item, ',');)
      if (!item.empty()) st.colons.push_back(item);
    st.generated = s.GetInt("generated", st.generated, 0, 100000);
    st.generated_seed0 = s.GetUint64("generated_seed0", st.generated_seed0, 0, kMaxSeed);
    st.family = s.GetString("family", st.family);
    if (st.family != "paper" && st.family != "realistic")
      throw Error("config " + s.where() + ": family '" + st.family + "' is neither paper nor realistic");
    st.complexity_lo = s.GetDouble("complexity_lo", st.complexity_lo, 0, 1.5);
    st.complexity_hi = s.GetDouble("complexity_hi", st.complexity_lo, st.complexity_lo, 1.5);
    if (st.colons.empty() == (st.generated == 0))
      throw Error("config " + s.where() + ": give either colons (e.g. C0) or generated (a count), not both or neither");
    t.stages.push_back(st);
  }
  if (t.stages.empty()) throw Error("config " + root.where() + ": no stages (add e.g. stages: [{colons: C0, steps: 1500000}])");
  root.CheckAllUsed();
  return t;
}

TrainConfig LoadTrainConfig(const std::string& path) {
  TrainConfig t = FromConfig(Config::LoadFile(path));
  t.yaml = ReadFile(path, "config");
  return t;
}

}  // namespace colonsim::rl
