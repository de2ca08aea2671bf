#include "colonsim/rl/learner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <numeric>

#include "colonsim/rl/gradient_step.h"

namespace colonsim::rl {
namespace {
const Collective kOneRank;  // a learner without a job's ranks is one
}  // namespace

double Scheduled(Schedule s, double start, double floor, double progress) {
  if (s == Schedule::kConstant) return start;
  return std::max(floor, start + (floor - start) * std::clamp(progress, 0.0, 1.0));
}

double TeacherCoef(const PpoConfig& c, double progress) {
  if (progress < c.teacher_from) return 0.0;
  return c.teacher_coef * std::max(0.0, 1.0 - (progress - c.teacher_from) / (c.teacher_until - c.teacher_from));
}

Learner::Learner(nn::Net* net, const PpoConfig& config, const Collective* ranks)
    : net_(net), config_(config), ranks_(ranks ? ranks : &kOneRank), adam_(net->buffer_size()) {}

// advantages normalised over the whole update buffer (ML-Agents), of every
// rank in a data-parallel job, as one buffer of all ranks' rollouts would be
void Learner::NormalizeAdvantages(const RolloutBuffer& buf) {
  norm_adv_ = buf.advantages;
  if (!config_.normalize_advantages || norm_adv_.empty()) return;
  double sum_count[2] = {0, static_cast<double>(norm_adv_.size())};
  for (float a : norm_adv_) sum_count[0] += a;
  ranks_->AllreduceSum(sum_count, 2);
  const double mean = sum_count[0] / sum_count[1];
  double var = 0;
  for (float a : norm_adv_) var += (a - mean) * (a - mean);
  ranks_->AllreduceSum(&var, 1);
  const double sd = std::sqrt(var / sum_count[1]) + 1e-8;
  for (float& a : norm_adv_) a = static_cast<float>((a - mean) / sd);
}

UpdateStats Learner::Update(const RolloutBuffer& buf, double progress, std::mt19937_64& rng) {
  const int L = buf.seq_len, B = buf.branches, H = buf.lstm, A = B * nn::kBranchSize, F = buf.frame_bytes;
  const int seqs_per_mb = config_.minibatch_size / L, n_mb = config_.minibatch_size;
  UpdateStats st;
  st.learning_rate = Scheduled(config_.lr_schedule, config_.learning_rate, 1e-10, progress);
  st.entropy_coef = Scheduled(config_.entropy_schedule, config_.entropy_coef, 1e-5, progress);
  st.clip_epsilon = Scheduled(config_.clip_schedule, config_.clip_epsilon, 0.1, progress);
  st.teacher_coef = TeacherCoef(config_, progress);
  const PpoCoefs coefs{st.clip_epsilon, config_.value_coef, st.entropy_coef, st.teacher_coef};

  NormalizeAdvantages(buf);

  obs_.resize(static_cast<size_t>(n_mb) * F);
  starts_.resize(n_mb);
  actions_.resize(n_mb * B);
  prev_.resize(n_mb * B);
  teacher_.resize(n_mb * B);
  h0_.resize(seqs_per_mb * H);
  c0_.resize(seqs_per_mb * H);
  for (auto* v : {&logp_, &values_old_, &adv_, &ret_, &values_, &dvalues_}) v->resize(n_mb);
  logits_.resize(n_mb * A);
  dlogits_.resize(n_mb * A);

  // the gradient averaged over the ranks (none: a single process), timed
  std::function<void(float*, size_t)> average;
  if (ranks_->distributed())
    average = [this, &st](float* grads, size_t n) {
      const auto t0 = std::chrono::steady_clock::now();
      ranks_->AllreduceMean(grads, n);
      st.allreduce_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
  net_->ZeroGrads();  // each BackwardAndStep leaves it zero for the next
  std::vector<int> order(buf.sequences());
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (size_t first = 0; first + seqs_per_mb <= order.size(); first += seqs_per_mb) {
      // gather whole sequences: their memory at the start, their steps after
      for (int j = 0; j < seqs_per_mb; ++j) {
        const int q = order[first + j], s0 = q * L, d0 = j * L;
        std::memcpy(&obs_[static_cast<size_t>(d0) * F], &buf.obs[static_cast<size_t>(s0) * F],
                    static_cast<size_t>(L) * F);
        std::copy_n(&buf.starts[s0], L, &starts_[d0]);
        std::copy_n(&buf.actions[s0 * B], L * B, &actions_[d0 * B]);
        std::copy_n(&buf.prev_actions[s0 * B], L * B, &prev_[d0 * B]);
        std::copy_n(&buf.teacher_actions[s0 * B], L * B, &teacher_[d0 * B]);
        std::copy_n(&buf.logp[s0], L, &logp_[d0]);
        std::copy_n(&buf.values[s0], L, &values_old_[d0]);
        std::copy_n(&norm_adv_[s0], L, &adv_[d0]);
        std::copy_n(&buf.returns[s0], L, &ret_[d0]);
        std::copy_n(&buf.h0[q * H], H, &h0_[j * H]);
        std::copy_n(&buf.c0[q * H], H, &c0_[j * H]);
      }
      nn::SeqBatch in;
      in.num_seqs = seqs_per_mb;
      in.seq_len = L;
      in.obs = obs_.data();
      in.h0 = h0_.data();
      in.c0 = c0_.data();
      in.prev_actions = net_->config().use_prev_action ? prev_.data() : nullptr;
      in.episode_start = starts_.data();
      net_->TrainForward(in, logits_.data(), values_.data());

      LossInput li;
      li.n = n_mb;
      li.logits = logits_.data();
      li.values = values_.data();
      li.actions = actions_.data();
      li.old_logp = logp_.data();
      li.old_values = values_old_.data();
      li.advantages = adv_.data();
      li.returns = ret_.data();
      li.teacher_actions = teacher_.data();
      const LossStats ls = PpoLoss(li, coefs, dlogits_.data(), dvalues_.data());

      st.grad_norm += BackwardAndStep(net_, &adam_, dlogits_.data(), dvalues_.data(),
                                      static_cast<float>(st.learning_rate), static_cast<float>(config_.max_grad_norm),
                                      average);

      st.loss.loss += ls.loss;
      st.loss.policy += ls.policy;
      st.loss.value += ls.value;
      st.loss.entropy += ls.entropy;
      st.loss.approx_kl += ls.approx_kl;
      st.loss.clip_fraction += ls.clip_fraction;
      st.loss.teacher += ls.teacher;
      ++st.minibatches;
    }
  }
  const double k = 1.0 / std::max(1, st.minibatches);
  st.loss.loss *= k, st.loss.policy *= k, st.loss.value *= k, st.loss.entropy *= k;
  st.loss.approx_kl *= k, st.loss.clip_fraction *= k, st.loss.teacher *= k, st.grad_norm *= k;
  return st;
}

}  // namespace colonsim::rl
