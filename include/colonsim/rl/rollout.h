// Rollout collection for PPO: N envs stepped time_horizon steps with the
// current policy, stored env-major so each env's steps form whole LSTM
// sequences (sample s = env * T + t). Collection only reads the network; the
// gradient step (learner.h) only reads the buffer, so the two can later live
// on different machines.
#ifndef COLONSIM_RL_ROLLOUT_H_
#define COLONSIM_RL_ROLLOUT_H_

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "colonsim/env/vec_env.h"
#include "colonsim/nn/net.h"
#include "colonsim/rl/ppo_config.h"

namespace colonsim::rl {

// one update's experience; shapes named once: E envs, T steps, L sequence
// length, Q = E*T/L sequences, B branches, H lstm units
struct RolloutBuffer {
  int num_envs = 0, horizon = 0, seq_len = 0, branches = 0, lstm = 0, frame_bytes = 0;
  std::vector<uint8_t> obs;          // [E*T, frame]
  std::vector<int32_t> actions;      // [E*T, B] branch indices 0..2
  std::vector<int32_t> prev_actions; // [E*T, B] the previous step's, -1 at an episode start
  nn::Buffer<float> logp;           // [E*T] log-prob of the actions under the collecting policy
  nn::Buffer<float> values;         // [E*T]
  nn::Buffer<float> rewards;        // [E*T]
  std::vector<uint8_t> dones;        // [E*T] the episode ended with this step
  std::vector<uint8_t> starts;       // [E*T] the episode began at this step
  nn::Buffer<float> advantages;     // [E*T] GAE
  nn::Buffer<float> returns;        // [E*T] advantages + values
  nn::Buffer<float> h0, c0;         // [Q, H] LSTM state before each sequence
  nn::Buffer<float> bootstrap;      // [E] value of the observation after the last step

  void Allocate(int e, int t, int l, int b, int h, int frame);
  int samples() const { return num_envs * horizon; }
  int sequences() const { return samples() / seq_len; }
};

// generalised advantage estimation over each env's steps (Schulman et al.
// 2016); an episode end cuts the recursion; the horizon is an end too
void ComputeGae(double gamma, double lambda, RolloutBuffer* buffer);

// an episode that ended during collection
struct EpisodeStat {
  double episode_return = 0;
  int length = 0;
  bool success = false;
  env::EndReason end = env::EndReason::kNone;
  double progress = 0;
  int perforations = 0;
};

class RolloutCollector {
 public:
  RolloutCollector(env::VecEnv* envs, nn::Net* net, uint64_t seed);

  // resets every env and the recurrent state (a run's start, or a resume)
  void Restart();
  // fills obs..bootstrap of `buffer` with time_horizon steps of every env
  void Collect(RolloutBuffer* buffer);
  // episodes finished since the last call
  std::vector<EpisodeStat> TakeFinished();
  // RNG state, for checkpoints (sampling must continue identically)
  std::string rng_state() const;
  void set_rng_state(const std::string& s);
  // wall-clock seconds spent in the network's inference
  double infer_seconds() const { return infer_s_; }
  void reset_infer_seconds() { infer_s_ = 0; }

 private:
  void Infer(const uint8_t* obs);

  env::VecEnv* envs_;
  nn::Net* net_;
  std::mt19937_64 rng_;
  int e_, b_, h_;
  nn::Buffer<float> h_state_, c_state_, logits_, value_;
  std::vector<int32_t> prev_;       // [E, B]
  std::vector<uint8_t> start_;      // [E] the current observation begins an episode
  std::vector<env::Action> actions_;
  std::vector<double> ep_return_;
  std::vector<int> ep_len_;
  std::vector<EpisodeStat> finished_;
  double infer_s_ = 0;
};

// samples one action per branch from logits [B*3]; returns the log-prob
float SampleActions(const float* logits, int branches, std::mt19937_64& rng, int32_t* out);

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_ROLLOUT_H_
