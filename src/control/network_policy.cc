#include "colonsim/control/network_policy.h"

#include "colonsim/common/error.h"
#include "colonsim/nn/checkpoint.h"

namespace colonsim::control {

NetworkPolicy::NetworkPolicy(const std::string& path) {
  const nn::NetConfig config = nn::ReadCheckpointConfig(path);
  net_ = std::make_unique<nn::Net>(config, 1);
  nn::LoadCheckpoint(path, net_.get(), nullptr);
  runner_ = std::make_unique<PolicyRunner>(net_.get(), 1);
}

void NetworkPolicy::Reset(uint64_t seed) {
  runner_->ResetAll();
  rng_.seed(seed ^ 0x5DEECE66Dull);
}

int NetworkPolicy::frame_size_px() const { return net_->config().input_size; }

env::Action NetworkPolicy::Act(const Image& frame, bool deterministic) {
  if (frame.width != net_->config().input_size || frame.height != net_->config().input_size)
    throw Error("policy: frames are " + std::to_string(frame.width) + " px but the network takes " +
                std::to_string(net_->config().input_size) + " px (set env.image_size to match)");
  runner_->Step(frame.rgb.data(), deterministic, rng_);
  return runner_->env_action(0);
}

std::unique_ptr<Controller> LoadPolicyController(const std::string& path, bool deterministic) {
  return std::make_unique<PolicyController>(std::make_unique<NetworkPolicy>(path), "policy:" + path, deterministic);
}

}  // namespace colonsim::control
