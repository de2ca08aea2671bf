#include "colonsim/rl/rollout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>

#include "colonsim/common/sampling.h"

namespace colonsim::rl {

void RolloutBuffer::Allocate(int e, int t, int l, int b, int h, int frame) {
  num_envs = e, horizon = t, seq_len = l, branches = b, lstm = h, frame_bytes = frame;
  const size_t n = static_cast<size_t>(e) * t;
  obs.assign(n * frame, 0);
  actions.assign(n * b, 0);
  prev_actions.assign(n * b, -1);
  logp.assign(n, 0.f);
  values.assign(n, 0.f);
  rewards.assign(n, 0.f);
  terminated.assign(n, 0);
  truncated.assign(n, 0);
  final_values.assign(n, 0.f);
  starts.assign(n, 0);
  advantages.assign(n, 0.f);
  returns.assign(n, 0.f);
  h0.assign(n / l * h, 0.f);
  c0.assign(n / l * h, 0.f);
  bootstrap.assign(e, 0.f);
}

void ComputeGae(double gamma, double lambda, RolloutBuffer* buf) {
  const int T = buf->horizon;
  for (int e = 0; e < buf->num_envs; ++e) {
    double next_advantage = 0;
    for (int t = T - 1; t >= 0; --t) {
      const int s = e * T + t;
      // V of the state step s led to (ComputeGae's comment in rollout.h)
      double next_value = t + 1 < T ? buf->values[s + 1] : buf->bootstrap[e];
      if (buf->truncated[s]) next_value = buf->final_values[s];
      if (buf->terminated[s]) next_value = 0;
      const double delta = buf->rewards[s] + gamma * next_value - buf->values[s];
      // step s + 1 is another episode's after an end
      const double carried = buf->done(s) ? 0.0 : gamma * lambda * next_advantage;
      next_advantage = delta + carried;
      buf->advantages[s] = static_cast<float>(next_advantage);
      buf->returns[s] = static_cast<float>(next_advantage + buf->values[s]);
    }
  }
}

float SampleActions(const float* logits, int branches, std::mt19937_64& rng, int32_t* out) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double logp = 0;
  for (int b = 0; b < branches; ++b) {
    const CategoricalSample s = SampleCategorical({logits + 3 * b, 3}, u(rng));
    out[b] = s.index;
    logp += s.log_prob;
  }
  return static_cast<float>(logp);
}

RolloutCollector::RolloutCollector(env::VecEnv* envs, nn::Net* net, uint64_t seed)
    : envs_(envs), net_(net), rng_(seed) {
  e_ = envs->num_envs();
  b_ = net->shape().num_branches;
  h_ = net->shape().lstm;
  h_state_.assign(e_ * h_, 0.f);
  c_state_.assign(e_ * h_, 0.f);
  logits_.assign(e_ * net->shape().act_dim, 0.f);
  value_.assign(e_, 0.f);
  prev_.assign(e_ * b_, -1);
  start_.assign(e_, 1);
  actions_.resize(e_);
  truncated_envs_.reserve(e_);
  final_obs_.assign(static_cast<size_t>(e_) * envs->frame_bytes(), 0);
  final_prev_.assign(e_ * b_, -1);
  final_h_.assign(e_ * h_, 0.f);
  final_c_.assign(e_ * h_, 0.f);
  final_logits_.assign(e_ * net->shape().act_dim, 0.f);
  final_value_.assign(e_, 0.f);
  ep_return_.assign(e_, 0.0);
  ep_len_.assign(e_, 0);
  net_->ReserveInference(e_);
}

void RolloutCollector::Restart() {
  envs_->Reset();
  std::fill(h_state_.begin(), h_state_.end(), 0.f);
  std::fill(c_state_.begin(), c_state_.end(), 0.f);
  std::fill(prev_.begin(), prev_.end(), -1);
  std::fill(start_.begin(), start_.end(), 1);
  std::fill(ep_return_.begin(), ep_return_.end(), 0.0);
  std::fill(ep_len_.begin(), ep_len_.end(), 0);
}

void RolloutCollector::Infer(const uint8_t* obs) {
  // a new episode starts from a zero memory
  for (int i = 0; i < e_; ++i)
    if (start_[i]) {
      std::fill_n(&h_state_[i * h_], h_, 0.f);
      std::fill_n(&c_state_[i * h_], h_, 0.f);
      std::fill_n(&prev_[i * b_], b_, -1);
    }
  nn::SeqBatch in;
  in.num_seqs = e_;
  in.seq_len = 1;
  in.obs = obs;
  in.h0 = h_state_.data();
  in.c0 = c_state_.data();
  in.prev_actions = net_->config().use_prev_action ? prev_.data() : nullptr;
  TimedInfer(in, logits_.data(), value_.data(), h_state_.data(), c_state_.data());
}

void RolloutCollector::TimedInfer(const nn::SeqBatch& in, float* logits, float* value, float* h_out,
                                  float* c_out) {
  const auto t0 = std::chrono::steady_clock::now();
  net_->Infer(in, logits, value, h_out, c_out);
  infer_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void RolloutCollector::ValueOfTruncated(int t, RolloutBuffer* buf) {
  truncated_envs_.clear();
  for (int e = 0; e < e_; ++e)
    if (envs_->truncated()[e]) truncated_envs_.push_back(e);
  if (truncated_envs_.empty()) return;
  // the memory and previous action are the ones the step's inference left:
  // what the policy would carry into the final observation had the episode
  // gone on (the next Infer zeroes them for the new episode)
  const int frame = envs_->frame_bytes();
  for (size_t j = 0; j < truncated_envs_.size(); ++j) {
    const int e = truncated_envs_[j];
    std::memcpy(&final_obs_[j * frame], envs_->final_observation(e), frame);
    std::copy_n(&h_state_[e * h_], h_, &final_h_[j * h_]);
    std::copy_n(&c_state_[e * h_], h_, &final_c_[j * h_]);
    std::copy_n(&prev_[e * b_], b_, &final_prev_[j * b_]);
  }
  nn::SeqBatch in;
  in.num_seqs = static_cast<int>(truncated_envs_.size());
  in.seq_len = 1;
  in.obs = final_obs_.data();
  in.h0 = final_h_.data();
  in.c0 = final_c_.data();
  in.prev_actions = net_->config().use_prev_action ? final_prev_.data() : nullptr;
  TimedInfer(in, final_logits_.data(), final_value_.data(), final_h_.data(), final_c_.data());
  for (size_t j = 0; j < truncated_envs_.size(); ++j)
    buf->final_values[truncated_envs_[j] * buf->horizon + t] = final_value_[j];
}

void RolloutCollector::Collect(RolloutBuffer* buf) {
  const int T = buf->horizon, L = buf->seq_len, A = net_->shape().act_dim;
  const int frame = envs_->frame_bytes();
  for (int t = 0; t < T; ++t) {
    // the memory at each sequence start is what training feeds in
    if (t % L == 0)
      for (int e = 0; e < e_; ++e) {
        const int q = (e * T + t) / L;
        const bool zero = start_[e];
        for (int k = 0; k < h_; ++k) {
          buf->h0[q * h_ + k] = zero ? 0.f : h_state_[e * h_ + k];
          buf->c0[q * h_ + k] = zero ? 0.f : c_state_[e * h_ + k];
        }
      }
    const uint8_t* obs = envs_->observations().data();
    for (int e = 0; e < e_; ++e) {
      const int s = e * T + t;
      std::memcpy(&buf->obs[static_cast<size_t>(s) * frame], obs + static_cast<size_t>(e) * frame, frame);
      buf->starts[s] = start_[e];
    }
    Infer(obs);
    for (int e = 0; e < e_; ++e) {
      const int s = e * T + t;
      std::copy_n(&prev_[e * b_], b_, &buf->prev_actions[s * b_]);
      int32_t* a = &buf->actions[s * b_];
      buf->logp[s] = SampleActions(&logits_[e * A], b_, rng_, a);
      buf->values[s] = value_[e];
      actions_[e] = env::Action{double(a[0] - 1), double(a[1] - 1), b_ > 2 ? double(a[2] - 1) : 0.0};
      std::copy_n(a, b_, &prev_[e * b_]);
    }
    envs_->Step(actions_);
    for (int e = 0; e < e_; ++e) {
      const int s = e * T + t;
      buf->rewards[s] = static_cast<float>(envs_->rewards()[e]);
      buf->terminated[s] = envs_->terminated()[e];
      buf->truncated[s] = envs_->truncated()[e];
      buf->final_values[s] = 0.f;
      start_[e] = envs_->dones()[e];
      ep_return_[e] += envs_->rewards()[e];
      ++ep_len_[e];
      if (envs_->dones()[e]) {
        EpisodeStat st;
        st.episode_return = ep_return_[e];
        st.length = ep_len_[e];
        st.end = envs_->ends()[e];
        st.success = st.end == env::EndReason::kCaecum;
        st.progress = envs_->last_info(e).max_progress;
        st.perforations = envs_->last_info(e).wall.perforations;
        finished_.push_back(st);
        ep_return_[e] = 0;
        ep_len_[e] = 0;
      }
    }
    ValueOfTruncated(t, buf);
  }
  // the value of what comes next, without advancing the memory
  const nn::Buffer<float> h = h_state_, c = c_state_;
  const std::vector<int32_t> prev = prev_;
  Infer(envs_->observations().data());
  for (int e = 0; e < e_; ++e) buf->bootstrap[e] = start_[e] ? 0.f : value_[e];
  h_state_ = h;
  c_state_ = c;
  prev_ = prev;
}

std::vector<EpisodeStat> RolloutCollector::TakeFinished() {
  std::vector<EpisodeStat> out;
  out.swap(finished_);
  return out;
}

std::string RolloutCollector::rng_state() const {
  std::ostringstream s;
  s << rng_;
  return s.str();
}

void RolloutCollector::set_rng_state(const std::string& state) {
  std::istringstream s(state);
  s >> rng_;
}

}  // namespace colonsim::rl
