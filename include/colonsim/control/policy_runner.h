// A recurrent policy (nn::Net) acting in N envs at once, one step at a time:
// each env's LSTM memory and previous action carried from step to step and
// zeroed where an episode ends, one batched forward pass per step, and per
// branch an action sampled from the softmax (or the most likely one) mapped
// onto env::Action. The learner's rollout collector and the evaluation's
// NetworkPolicy both act through it, so a policy acts in evaluation exactly
// as it did while it was trained.
//
// Shapes: N envs, B = nn::kNumBranches branches of K = nn::kBranchSize
// actions, H lstm units.
#ifndef COLONSIM_CONTROL_POLICY_RUNNER_H_
#define COLONSIM_CONTROL_POLICY_RUNNER_H_

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "colonsim/env/colon_env.h"
#include "colonsim/nn/net.h"

namespace colonsim::control {

// one action per branch from one env's logits [B*K]: drawn with one uniform
// draw of `rng` per branch, in branch order, or (deterministic) the branch's
// largest logit, the first on a tie, with no draw. Writes the branch indices
// to `actions` [B]; returns their joint log-probability (the branches' sum).
float ChooseActions(std::span<const float> logits, bool deterministic, std::mt19937_64& rng,
                    std::span<int32_t> actions);

// branch indices 0, 1, 2 as the rotations -1, 0, +1 of pitch, yaw and roll
env::Action ToEnvAction(std::span<const int32_t> actions);

class PolicyRunner {
 public:
  // `net` is borrowed and must outlive the runner; every memory starts zero
  PolicyRunner(nn::Net* net, int num_envs);

  int num_envs() const { return n_; }

  // zeroes the memory and previous action of every env, or of each env e
  // with done[e] set (its next observation starts an episode)
  void ResetAll();
  void Reset(std::span<const uint8_t> done);

  // one step of every env on `obs` [N, S, S, 3]: the forward pass advances
  // each memory, then each env's actions are chosen in env order
  // (ChooseActions)
  void Step(const uint8_t* obs, bool deterministic, std::mt19937_64& rng);

  // env e's branch indices [B] at its last Step, which are the previous
  // actions its next Step takes in; -1 after a reset
  std::span<const int32_t> actions(int e) const { return {&actions_[e * b_], static_cast<size_t>(b_)}; }
  env::Action env_action(int e) const { return ToEnvAction(actions(e)); }
  // the last Step's joint log-probability of actions(e), and value, of env e
  float log_prob(int e) const { return log_prob_[e]; }
  float value(int e) const { return value_[e]; }
  // env e's memory [H], as its next Step takes it in
  std::span<const float> h(int e) const { return {&h_[e * h_size_], static_cast<size_t>(h_size_)}; }
  std::span<const float> c(int e) const { return {&c_[e * h_size_], static_cast<size_t>(h_size_)}; }

  // [envs.size()]: the value of observation j of `obs` [envs.size(), S, S, 3]
  // under env envs[j]'s memory and previous action, every memory left as it
  // is (a truncated episode's final state, the state after a rollout); valid
  // until the next call
  std::span<const float> PeekValues(std::span<const int> envs, const uint8_t* obs);

 private:
  nn::Net* net_;
  int n_, b_, h_size_;
  nn::Buffer<float> h_, c_;        // [N, H]
  std::vector<int32_t> actions_;   // [N, B]
  nn::Buffer<float> logits_;       // [N, B*K]
  nn::Buffer<float> value_;        // [N]
  std::vector<float> log_prob_;    // [N]
  // PeekValues' gathered inputs, sized for N
  nn::Buffer<float> peek_h_, peek_c_, peek_value_;
  std::vector<int32_t> peek_actions_;
};

}  // namespace colonsim::control

#endif  // COLONSIM_CONTROL_POLICY_RUNNER_H_
