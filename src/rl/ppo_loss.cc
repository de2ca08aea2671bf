#include "colonsim/rl/ppo_loss.h"

#include <algorithm>
#include <cmath>

#include "colonsim/common/sampling.h"

namespace colonsim::rl {

LossStats PpoLoss(const LossInput& in, const PpoCoefs& k, float* dlogits, float* dvalues) {
  LossStats st;
  constexpr int B = nn::kNumBranches, K = nn::kBranchSize, A = B * K;
  int real = 0;
  for (int s = 0; s < in.n; ++s) real += !in.mask || in.mask[s];
  std::fill_n(dlogits, static_cast<size_t>(in.n) * A, 0.f);
  std::fill_n(dvalues, in.n, 0.f);
  if (real == 0) return st;
  const double inv = 1.0 / real, eps = k.clip_epsilon;
  int taught = 0;
  if (in.teacher_actions && k.teacher_coef > 0)
    for (int s = 0; s < in.n; ++s) taught += (!in.mask || in.mask[s]) && in.teacher_actions[s * B] >= 0;
  const double teacher_w = taught ? k.teacher_coef / taught : 0.0;
  for (int s = 0; s < in.n; ++s) {
    if (in.mask && !in.mask[s]) continue;
    // per-branch softmax; the joint log-prob is the sum over branches
    double p[B][K], logp = 0, entropy = 0, branch_h[B];
    for (int b = 0; b < B; ++b) {
      Softmax({in.logits + static_cast<size_t>(s) * A + K * b, K}, p[b]);
      double h = 0;
      for (int j = 0; j < K; ++j) h -= p[b][j] > 0 ? p[b][j] * std::log(p[b][j]) : 0.0;
      branch_h[b] = h;
      entropy += h;
      const int a = in.actions[s * B + b];
      logp += std::log(std::max(p[b][a], 1e-30));
    }
    const double adv = in.advantages[s];
    const double log_ratio = logp - in.old_logp[s];
    const double r = std::exp(log_ratio);
    const double rc = std::clamp(r, 1 - eps, 1 + eps);
    // min(r A, rc A): the unclipped term carries the gradient when it is the min
    const bool unclipped = r * adv <= rc * adv;
    st.policy -= std::min(r * adv, rc * adv) * inv;
    st.approx_kl += ((r - 1) - log_ratio) * inv;
    st.clip_fraction += (std::abs(r - 1) > eps) * inv;
    const double dpolicy_dr = unclipped ? -adv * inv : 0.0;
    st.entropy += entropy * inv;
    for (int b = 0; b < B; ++b) {
      const int a = in.actions[s * B + b];
      float* d = dlogits + static_cast<size_t>(s) * A + K * b;
      for (int j = 0; j < K; ++j) {
        // d logp / dz_j = [j == a] - p_j ; d H / dz_j = -p_j (log p_j + H)
        const double dlogp = (j == a ? 1.0 : 0.0) - p[b][j];
        const double dh = -p[b][j] * (std::log(std::max(p[b][j], 1e-30)) + branch_h[b]);
        d[j] = static_cast<float>(dpolicy_dr * r * dlogp - k.entropy_coef * inv * dh);
      }
    }
    if (teacher_w > 0 && in.teacher_actions[s * B] >= 0) {
      // -log p(teacher's) per branch: d / dz_j = p_j - [j == teacher's]
      for (int b = 0; b < B; ++b) {
        const int a = in.teacher_actions[s * B + b];
        st.teacher -= std::log(std::max(p[b][a], 1e-30)) / taught;
        float* d = dlogits + static_cast<size_t>(s) * A + K * b;
        for (int j = 0; j < K; ++j) d[j] += static_cast<float>(teacher_w * (p[b][j] - (j == a ? 1.0 : 0.0)));
      }
    }
    // value, clipped around the collecting policy's estimate (ML-Agents)
    const double v = in.values[s], v_old = in.old_values[s], ret = in.returns[s];
    const double vc = v_old + std::clamp(v - v_old, -eps, eps);
    const double lu = (v - ret) * (v - ret), lc = (vc - ret) * (vc - ret);
    st.value += std::max(lu, lc) * inv;
    double dv;
    if (lu >= lc) {
      dv = 2 * (v - ret);
    } else {
      dv = std::abs(v - v_old) < eps ? 2 * (vc - ret) : 0.0;  // clipped: flat in v
    }
    dvalues[s] = static_cast<float>(k.value_coef * inv * dv);
  }
  st.loss = st.policy + k.value_coef * st.value - k.entropy_coef * st.entropy + k.teacher_coef * st.teacher;
  return st;
}

}  // namespace colonsim::rl
