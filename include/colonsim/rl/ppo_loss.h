// PPO's loss over one minibatch and its exact gradient with respect to the
// network's outputs (logits per branch, value): what the learner hands to the
// network's backward.
//   loss = policy + value_coef * value - entropy_coef * entropy   (ML-Agents)
//   policy  = -mean min(r A, clip(r, 1-eps, 1+eps) A), r = exp(logp - logp_old)
//   value   = mean max((v - R)^2, (v_old + clip(v - v_old, -eps, eps) - R)^2)
//   entropy = mean sum over branches of the branch's entropy
// and, with a teacher (kickstarting, Schmitt et al. 2018), + teacher_coef *
//   teacher = mean over samples with a teacher action of -sum_b log p_b(teacher's)
// Means are over the real (unmasked) samples.
#ifndef COLONSIM_RL_PPO_LOSS_H_
#define COLONSIM_RL_PPO_LOSS_H_

#include <cstdint>

#include "colonsim/nn/net_config.h"

namespace colonsim::rl {

struct PpoCoefs {
  double clip_epsilon = 0.2;
  double value_coef = 0.5;
  double entropy_coef = 0.01;
  double teacher_coef = 0.0;  // 0: no teacher term
};

// one minibatch of n samples (pointers into a rollout buffer); shapes: B =
// nn::kNumBranches branches of K = nn::kBranchSize actions
struct LossInput {
  int n = 0;
  const float* logits = nullptr;     // [n, B*K] network output
  const float* values = nullptr;     // [n]      network output
  const int32_t* actions = nullptr;  // [n, B]   taken, 0..K-1
  const float* old_logp = nullptr;   // [n]
  const float* old_values = nullptr; // [n]
  const float* advantages = nullptr; // [n] (already normalised if wanted)
  const float* returns = nullptr;    // [n]
  const uint8_t* mask = nullptr;     // [n] 1 real, 0 padding; nullptr: all real
  const int32_t* teacher_actions = nullptr;  // [n, B] the teacher's, 0..K-1, -1: none; nullptr: no teacher
};

struct LossStats {
  double loss = 0, policy = 0, value = 0, entropy = 0;
  double approx_kl = 0;   // mean (r - 1) - log r (Schulman's unbiased estimator)
  double clip_fraction = 0;
  double teacher = 0;     // cross-entropy to the teacher's actions (nats, summed over branches)
};

// returns the loss terms; writes dLoss/dlogits [n, B*K] and dLoss/dvalues [n]
// (zero for padding)
LossStats PpoLoss(const LossInput& in, const PpoCoefs& coefs, float* dlogits, float* dvalues);

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_PPO_LOSS_H_
