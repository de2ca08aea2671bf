// PPO's gradient step: epochs of minibatches over one rollout buffer. It
// reads the buffer and writes the network, nothing else (a data-parallel
// version would all-reduce the gradient between the backward and Adam's
// step, both in BackwardAndStep, gradient_step.h).
#ifndef COLONSIM_RL_LEARNER_H_
#define COLONSIM_RL_LEARNER_H_

#include <random>
#include <vector>

#include "colonsim/nn/net.h"
#include "colonsim/nn/optim.h"
#include "colonsim/rl/ppo_config.h"
#include "colonsim/rl/ppo_loss.h"
#include "colonsim/rl/rollout.h"

namespace colonsim::rl {

struct UpdateStats {
  LossStats loss;        // means over the update's minibatches
  double grad_norm = 0;  // mean global norm before clipping
  double learning_rate = 0, entropy_coef = 0, clip_epsilon = 0;
  int minibatches = 0;
};

// the value of a schedule at `progress` in [0, 1] of the run: ML-Agents'
// linear decay goes from `start` to `floor`
double Scheduled(Schedule s, double start, double floor, double progress);

class Learner {
 public:
  Learner(nn::Net* net, const PpoConfig& config);

  // advantages normalised over the buffer, then `epochs` passes of shuffled
  // whole sequences in minibatches; `progress` drives the schedules
  UpdateStats Update(const RolloutBuffer& buffer, double progress, std::mt19937_64& rng);

  nn::Adam& adam() { return adam_; }

 private:
  nn::Net* net_;
  PpoConfig config_;
  nn::Adam adam_;
  // minibatch gathers and outputs, sized once
  std::vector<uint8_t> obs_, starts_;
  std::vector<int32_t> actions_, prev_;
  nn::Buffer<float> h0_, c0_, logp_, values_old_, adv_, ret_, logits_, values_, dlogits_, dvalues_, norm_adv_;
};

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_LEARNER_H_
