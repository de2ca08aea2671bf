#include "colonsim/control/policy_runner.h"

#include <algorithm>

#include "colonsim/common/sampling.h"

namespace colonsim::control {

float ChooseActions(std::span<const float> logits, bool deterministic, std::mt19937_64& rng,
                    std::span<int32_t> actions) {
  constexpr int K = nn::kBranchSize;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double log_prob = 0;
  for (size_t b = 0; b < actions.size(); ++b) {
    const std::span<const float> z = logits.subspan(b * K, K);
    if (deterministic) {
      const int k = static_cast<int>(std::max_element(z.begin(), z.end()) - z.begin());
      double log_probs[K];
      LogSoftmax(z, log_probs);
      actions[b] = k;
      log_prob += log_probs[k];
    } else {
      const CategoricalSample s = SampleCategorical(z, u(rng));
      actions[b] = s.index;
      log_prob += s.log_prob;
    }
  }
  return static_cast<float>(log_prob);
}

env::Action ToEnvAction(std::span<const int32_t> actions) {
  return env::Action{double(actions[0] - 1), double(actions[1] - 1), double(actions[2] - 1)};
}

PolicyRunner::PolicyRunner(nn::Net* net, int num_envs)
    : net_(net), n_(num_envs), b_(net->shape().num_branches), h_size_(net->shape().lstm) {
  h_.assign(static_cast<size_t>(n_) * h_size_, 0.f);
  c_.assign(h_.size(), 0.f);
  actions_.assign(static_cast<size_t>(n_) * b_, -1);
  logits_.assign(static_cast<size_t>(n_) * net->shape().act_dim, 0.f);
  value_.assign(n_, 0.f);
  log_prob_.assign(n_, 0.f);
  peek_h_ = h_;
  peek_c_ = c_;
  peek_actions_ = actions_;
  peek_value_ = value_;
  net_->ReserveInference(n_);
}

void PolicyRunner::ResetAll() {
  std::fill(h_.begin(), h_.end(), 0.f);
  std::fill(c_.begin(), c_.end(), 0.f);
  std::fill(actions_.begin(), actions_.end(), -1);
}

void PolicyRunner::Reset(std::span<const uint8_t> done) {
  for (int e = 0; e < n_; ++e) {
    if (!done[e]) continue;
    std::fill_n(&h_[e * h_size_], h_size_, 0.f);
    std::fill_n(&c_[e * h_size_], h_size_, 0.f);
    std::fill_n(&actions_[e * b_], b_, -1);
  }
}

void PolicyRunner::Step(const uint8_t* obs, bool deterministic, std::mt19937_64& rng) {
  nn::SeqBatch in;
  in.num_seqs = n_;
  in.obs = obs;
  in.h0 = h_.data();
  in.c0 = c_.data();
  in.prev_actions = net_->config().use_prev_action ? actions_.data() : nullptr;
  net_->Infer(in, logits_.data(), value_.data(), h_.data(), c_.data());
  const int A = net_->shape().act_dim;
  for (int e = 0; e < n_; ++e)
    log_prob_[e] = ChooseActions({&logits_[e * A], static_cast<size_t>(A)}, deterministic, rng,
                                 {&actions_[e * b_], static_cast<size_t>(b_)});
}

std::span<const float> PolicyRunner::PeekValues(std::span<const int> envs, const uint8_t* obs) {
  const int m = static_cast<int>(envs.size());
  if (m == 0) return {};
  for (int j = 0; j < m; ++j) {
    const int e = envs[j];
    std::copy_n(&h_[e * h_size_], h_size_, &peek_h_[j * h_size_]);
    std::copy_n(&c_[e * h_size_], h_size_, &peek_c_[j * h_size_]);
    std::copy_n(&actions_[e * b_], b_, &peek_actions_[j * b_]);
  }
  nn::SeqBatch in;
  in.num_seqs = m;
  in.obs = obs;
  in.h0 = peek_h_.data();
  in.c0 = peek_c_.data();
  in.prev_actions = net_->config().use_prev_action ? peek_actions_.data() : nullptr;
  net_->Infer(in, logits_.data(), peek_value_.data(), nullptr, nullptr);
  return {peek_value_.data(), static_cast<size_t>(m)};
}

}  // namespace colonsim::control
