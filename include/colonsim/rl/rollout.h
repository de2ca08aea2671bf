// Rollout collection for PPO: N envs stepped time_horizon steps with the
// current policy, stored env-major so each env's steps form whole LSTM
// sequences (sample s = env * T + t). Collection only reads the network; the
// gradient step (learner.h) only reads the buffer, so the two can later live
// on different machines.
#ifndef COLONSIM_RL_ROLLOUT_H_
#define COLONSIM_RL_ROLLOUT_H_

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "colonsim/control/controller.h"
#include "colonsim/control/policy_runner.h"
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
  std::vector<int32_t> teacher_actions; // [E*T, B] the teacher's in the same state, -1: no teacher
  nn::Buffer<float> logp;           // [E*T] log-prob of the actions under the collecting policy
  nn::Buffer<float> values;         // [E*T]
  nn::Buffer<float> rewards;        // [E*T]
  std::vector<uint8_t> terminated;   // [E*T] the episode reached a terminal state with this step
  std::vector<uint8_t> truncated;    // [E*T] the env's time limit cut the episode after this step
  nn::Buffer<float> final_values;   // [E*T] where truncated: value of the state it stopped in; else 0
  std::vector<uint8_t> starts;       // [E*T] the episode began at this step
  nn::Buffer<float> advantages;     // [E*T] GAE
  nn::Buffer<float> returns;        // [E*T] advantages + values
  nn::Buffer<float> h0, c0;         // [Q, H] LSTM state before each sequence
  nn::Buffer<float> bootstrap;      // [E] value of the observation after the last step

  void Allocate(int e, int t, int l, int b, int h, int frame);
  int samples() const { return num_envs * horizon; }
  int sequences() const { return samples() / seq_len; }
  // the episode ended with step s, either way
  bool done(int s) const { return terminated[s] || truncated[s]; }
};

// generalised advantage estimation over each env's steps (Schulman et al.
// 2016). The value after step s bootstraps the step's TD error: the next
// step's value, `bootstrap` after the rollout's last step, `final_values`
// after a truncation (the time limit stops the episode, not its future),
// nothing after a terminal state. The advantage recursion stops at any
// episode end, as the next step belongs to another episode.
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

// steps N envs with the current policy through a control::PolicyRunner,
// which carries each env's memory, and records what PPO needs
class RolloutCollector {
 public:
  // `envs` and `net` are borrowed; `seed` seeds the action sampling
  RolloutCollector(env::VecEnv* envs, nn::Net* net, uint64_t seed);

  // asks an oracle (one per env) for its action in every state the policy
  // acts in, into teacher_actions: what kickstarting pulls the policy towards;
  // blind_only keeps only those in states whose detector sees no lumen
  void SetTeacher(const control::OracleConfig& config, bool blind_only = false);
  // resets every env and the recurrent state (a run's start, or a resume)
  void Restart();
  // fills obs..bootstrap of `buffer` with time_horizon steps of every env
  // (all but advantages and returns)
  void Collect(RolloutBuffer* buffer);
  // episodes finished since the last call
  std::vector<EpisodeStat> TakeFinished();
  // RNG state, for checkpoints (sampling must continue identically)
  std::string rng_state() const;
  void set_rng_state(const std::string& s);
  // wall-clock seconds spent in the policy's forward passes
  double infer_seconds() const { return infer_s_; }
  void reset_infer_seconds() { infer_s_ = 0; }

 private:
  // step t's observations, the policy's input memory and its choice, into
  // `buffer`; the envs' actions ready to step
  void Act(int t, RolloutBuffer* buffer);
  // step t's rewards and ends into `buffer`; finished episodes into finished_
  void Record(int t, RolloutBuffer* buffer);
  // final_values of step t: the value of each truncated env's final
  // observation under the memory its episode had reached (one forward pass
  // for those envs only, none when no env was truncated)
  void ValueOfTruncated(int t, RolloutBuffer* buffer);
  // the runner's PeekValues, its time added to infer_seconds
  std::span<const float> TimedPeek(std::span<const int> envs, const uint8_t* obs);

  env::VecEnv* envs_;
  control::PolicyRunner runner_;
  std::mt19937_64 rng_;
  int e_;
  std::vector<uint8_t> start_;      // [E] the current observation begins an episode
  std::vector<env::Action> actions_;
  std::vector<control::OracleController> teachers_;  // [E] or none
  bool teach_blind_only_ = false;
  std::vector<int> all_envs_;       // 0..E-1
  // the truncated envs and their final observations, sized for all E
  std::vector<int> truncated_envs_;
  std::vector<uint8_t> final_obs_;
  std::vector<double> ep_return_;
  std::vector<int> ep_len_;
  std::vector<EpisodeStat> finished_;
  double infer_s_ = 0;
};

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_ROLLOUT_H_
