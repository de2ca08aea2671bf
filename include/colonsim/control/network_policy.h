// A trained actor-critic (nn::Net checkpoint) as a Policy: one frame in, one
// discrete action per branch out, its LSTM memory carried across steps by a
// one-env PolicyRunner, as in training.
#ifndef COLONSIM_CONTROL_NETWORK_POLICY_H_
#define COLONSIM_CONTROL_NETWORK_POLICY_H_

#include <memory>
#include <random>
#include <string>

#include "colonsim/control/controller.h"
#include "colonsim/control/policy_runner.h"
#include "colonsim/nn/net.h"

namespace colonsim::control {

class NetworkPolicy : public Policy {
 public:
  // loads a checkpoint written by `colonsim train`; throws Error naming the
  // file if it is missing, corrupt or not a policy
  explicit NetworkPolicy(const std::string& checkpoint_path);
  void Reset(uint64_t seed) override;
  env::Action Act(const Image& frame, bool deterministic) override;
  int frame_size_px() const override;
  const nn::Net& net() const { return *net_; }

 private:
  std::unique_ptr<nn::Net> net_;
  std::unique_ptr<PolicyRunner> runner_;  // acts with net_
  std::mt19937_64 rng_;
};

// eval's policy:PATH; `deterministic` takes each branch's most likely action
std::unique_ptr<Controller> LoadPolicyController(const std::string& checkpoint_path, bool deterministic = false);

}  // namespace colonsim::control

#endif  // COLONSIM_CONTROL_NETWORK_POLICY_H_
