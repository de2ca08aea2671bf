#include "colonsim/control/network_policy.h"

#include <algorithm>

#include "colonsim/common/error.h"
#include "colonsim/common/sampling.h"
#include "colonsim/nn/checkpoint.h"

namespace colonsim::control {

NetworkPolicy::NetworkPolicy(const std::string& path) {
  const nn::NetConfig config = nn::ReadCheckpointConfig(path);
  net_ = std::make_unique<nn::Net>(config, 1);
  nn::LoadCheckpoint(path, net_.get(), nullptr);
  net_->ReserveInference(1);
  h_.assign(net_->shape().lstm, 0.f);
  c_.assign(net_->shape().lstm, 0.f);
  logits_.assign(net_->shape().act_dim, 0.f);
  prev_.assign(net_->shape().num_branches, -1);
}

void NetworkPolicy::Reset(uint64_t seed) {
  std::fill(h_.begin(), h_.end(), 0.f);
  std::fill(c_.begin(), c_.end(), 0.f);
  std::fill(prev_.begin(), prev_.end(), -1);
  rng_.seed(seed ^ 0x5DEECE66Dull);
}

int NetworkPolicy::frame_size_px() const { return net_->config().input_size; }

env::Action NetworkPolicy::Act(const Image& frame, bool deterministic) {
  if (frame.width != net_->config().input_size || frame.height != net_->config().input_size)
    throw Error("policy: frames are " + std::to_string(frame.width) + " px but the network takes " +
                std::to_string(net_->config().input_size) + " px (set env.image_size to match)");
  nn::SeqBatch in;
  in.num_seqs = 1;
  in.obs = frame.rgb.data();
  in.h0 = h_.data();
  in.c0 = c_.data();
  in.prev_actions = net_->config().use_prev_action ? prev_.data() : nullptr;
  net_->Infer(in, logits_.data(), &value_, h_.data(), c_.data());
  const int branches = net_->shape().num_branches;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double a[3] = {0, 0, 0};
  for (int b = 0; b < branches && b < 3; ++b) {
    const float* z = &logits_[3 * b];
    const int k = deterministic ? static_cast<int>(std::max_element(z, z + 3) - z)
                                : SampleCategorical({z, 3}, u(rng_)).index;
    prev_[b] = k;
    a[b] = k - 1;
  }
  return env::Action{a[0], a[1], a[2]};
}

std::unique_ptr<Controller> LoadPolicyController(const std::string& path, bool deterministic) {
  return std::make_unique<PolicyController>(std::make_unique<NetworkPolicy>(path), "policy:" + path, deterministic);
}

}  // namespace colonsim::control
