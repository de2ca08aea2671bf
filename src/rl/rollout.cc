#include "colonsim/rl/rollout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>

namespace colonsim::rl {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void RolloutBuffer::Allocate(int e, int t, int l, int b, int h, int frame) {
  num_envs = e, horizon = t, seq_len = l, branches = b, lstm = h, frame_bytes = frame;
  const size_t n = static_cast<size_t>(e) * t;
  obs.assign(n * frame, 0);
  actions.assign(n * b, 0);
  prev_actions.assign(n * b, -1);
  teacher_actions.assign(n * b, -1);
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

RolloutCollector::RolloutCollector(env::VecEnv* envs, nn::Net* net, uint64_t seed)
    : envs_(envs), runner_(net, envs->num_envs()), rng_(seed), e_(envs->num_envs()) {
  start_.assign(e_, 1);
  actions_.resize(e_);
  all_envs_.resize(e_);
  std::iota(all_envs_.begin(), all_envs_.end(), 0);
  truncated_envs_.reserve(e_);
  final_obs_.assign(static_cast<size_t>(e_) * envs->frame_bytes(), 0);
  ep_return_.assign(e_, 0.0);
  ep_len_.assign(e_, 0);
}

void RolloutCollector::SetTeacher(const control::OracleConfig& config, bool blind_only) {
  teachers_.assign(e_, control::OracleController(config));
  teach_blind_only_ = blind_only;
}

void RolloutCollector::Restart() {
  envs_->Reset();
  runner_.ResetAll();
  std::fill(start_.begin(), start_.end(), 1);
  std::fill(ep_return_.begin(), ep_return_.end(), 0.0);
  std::fill(ep_len_.begin(), ep_len_.end(), 0);
}

void RolloutCollector::Collect(RolloutBuffer* buf) {
  for (int t = 0; t < buf->horizon; ++t) {
    Act(t, buf);
    envs_->Step(actions_);
    Record(t, buf);
    ValueOfTruncated(t, buf);
    runner_.Reset(envs_->dones());  // an episode that ended starts the next from a zero memory
  }
  // the value of what comes next, the memory left for the next Collect
  const std::span<const float> next = TimedPeek(all_envs_, envs_->observations().data());
  for (int e = 0; e < e_; ++e) buf->bootstrap[e] = start_[e] ? 0.f : next[e];
}

void RolloutCollector::Act(int t, RolloutBuffer* buf) {
  const int T = buf->horizon, L = buf->seq_len, B = buf->branches, H = buf->lstm;
  const int frame = envs_->frame_bytes();
  const uint8_t* obs = envs_->observations().data();
  for (int e = 0; e < e_; ++e) {
    const int s = e * T + t;
    if (t % L == 0) {  // the memory at each sequence start is what training feeds in
      std::copy_n(runner_.h(e).data(), H, &buf->h0[s / L * H]);
      std::copy_n(runner_.c(e).data(), H, &buf->c0[s / L * H]);
    }
    std::memcpy(&buf->obs[static_cast<size_t>(s) * frame], obs + static_cast<size_t>(e) * frame, frame);
    buf->starts[s] = start_[e];
    std::copy_n(runner_.actions(e).data(), B, &buf->prev_actions[s * B]);
    if (teachers_.empty()) continue;
    if (start_[e]) teachers_[e].Reset(0);
    // its rotations as branch indices; it inserts by its own rule, which the
    // policy does not choose (the env's insertion rule does). It acts in every
    // state, taught or not, as it tracks where along the centreline it is
    const env::Action a = teachers_[e].ActOn(envs_->env(e));
    const bool taught = !teach_blind_only_ || !envs_->env(e).info().lumen.detected;
    const double rotations[] = {a.pitch, a.yaw, a.roll};
    for (int b = 0; b < B; ++b)
      buf->teacher_actions[s * B + b] =
          taught ? static_cast<int32_t>(std::lround(std::clamp(rotations[b], -1.0, 1.0))) + 1 : -1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  runner_.Step(obs, /*deterministic=*/false, rng_);
  infer_s_ += SecondsSince(t0);
  for (int e = 0; e < e_; ++e) {
    const int s = e * T + t;
    std::copy_n(runner_.actions(e).data(), B, &buf->actions[s * B]);
    buf->logp[s] = runner_.log_prob(e);
    buf->values[s] = runner_.value(e);
    actions_[e] = runner_.env_action(e);
  }
}

void RolloutCollector::Record(int t, RolloutBuffer* buf) {
  for (int e = 0; e < e_; ++e) {
    const int s = e * buf->horizon + t;
    buf->rewards[s] = static_cast<float>(envs_->rewards()[e]);
    buf->terminated[s] = envs_->terminated()[e];
    buf->truncated[s] = envs_->truncated()[e];
    buf->final_values[s] = 0.f;
    start_[e] = envs_->dones()[e];
    ep_return_[e] += envs_->rewards()[e];
    ++ep_len_[e];
    if (!envs_->dones()[e]) continue;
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

void RolloutCollector::ValueOfTruncated(int t, RolloutBuffer* buf) {
  truncated_envs_.clear();
  for (int e = 0; e < e_; ++e)
    if (envs_->truncated()[e]) truncated_envs_.push_back(e);
  if (truncated_envs_.empty()) return;
  // the memory and previous action are the ones the step left: what the
  // policy would carry into the final observation had the episode gone on
  const int frame = envs_->frame_bytes();
  for (size_t j = 0; j < truncated_envs_.size(); ++j)
    std::memcpy(&final_obs_[j * frame], envs_->final_observation(truncated_envs_[j]), frame);
  const std::span<const float> values = TimedPeek(truncated_envs_, final_obs_.data());
  for (size_t j = 0; j < truncated_envs_.size(); ++j)
    buf->final_values[truncated_envs_[j] * buf->horizon + t] = values[j];
}

std::span<const float> RolloutCollector::TimedPeek(std::span<const int> envs, const uint8_t* obs) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::span<const float> values = runner_.PeekValues(envs, obs);
  infer_s_ += SecondsSince(t0);
  return values;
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
