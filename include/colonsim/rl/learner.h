// PPO's gradient step: epochs of minibatches over one rollout buffer. It
// reads the buffer and writes the network, nothing else. In a data-parallel
// job (collective.h) every rank runs it on its own buffer: the advantages are
// normalised over all ranks' buffers and each minibatch's gradient is
// averaged over the ranks before Adam's step (BackwardAndStep,
// gradient_step.h), so every rank's network stays the same.
#ifndef COLONSIM_RL_LEARNER_H_
#define COLONSIM_RL_LEARNER_H_

#include <random>
#include <vector>

#include "colonsim/nn/net.h"
#include "colonsim/nn/optim.h"
#include "colonsim/rl/collective.h"
#include "colonsim/rl/ppo_config.h"
#include "colonsim/rl/ppo_loss.h"
#include "colonsim/rl/rollout.h"

namespace colonsim::rl {

struct UpdateStats {
  LossStats loss;        // means over the update's minibatches
  double grad_norm = 0;  // mean global norm before clipping
  double learning_rate = 0, entropy_coef = 0, clip_epsilon = 0, teacher_coef = 0;
  int minibatches = 0;
  double allreduce_s = 0;  // wall clock spent averaging gradients over ranks
};

// the value of a schedule at `progress` in [0, 1] of the run: ML-Agents'
// linear decay goes from `start` to `floor`
double Scheduled(Schedule s, double start, double floor, double progress);
// the teacher term's weight at `progress`: 0 before ppo.teacher_from of the
// run, then ppo.teacher_coef falling linearly to 0 at ppo.teacher_until
double TeacherCoef(const PpoConfig& config, double progress);

class Learner {
 public:
  // `ranks`: the data-parallel job's (borrowed); nullptr: one process
  Learner(nn::Net* net, const PpoConfig& config, const Collective* ranks = nullptr);

  // advantages normalised over the buffer, then `epochs` passes of shuffled
  // whole sequences in minibatches; `progress` drives the schedules
  UpdateStats Update(const RolloutBuffer& buffer, double progress, std::mt19937_64& rng);

  nn::Adam& adam() { return adam_; }

 private:
  // norm_adv_: the buffer's advantages, normalised when the config says so
  void NormalizeAdvantages(const RolloutBuffer& buffer);

  nn::Net* net_;
  PpoConfig config_;
  const Collective* ranks_;
  nn::Adam adam_;
  // minibatch gathers and outputs, sized once
  std::vector<uint8_t> obs_, starts_;
  std::vector<int32_t> actions_, prev_, teacher_;
  nn::Buffer<float> h0_, c0_, logp_, values_old_, adv_, ret_, logits_, values_, dlogits_, dvalues_, norm_adv_;
};

}  // namespace colonsim::rl

#endif  // COLONSIM_RL_LEARNER_H_
