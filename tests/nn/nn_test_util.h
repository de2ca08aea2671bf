// Shared pieces of the nn tests: random batches, a PPO-shaped loss with its
// exact gradient, a central-difference checker, and a thread that keeps a
// core busy.
#ifndef COLONSIM_TESTS_NN_NN_TEST_UTIL_H_
#define COLONSIM_TESTS_NN_NN_TEST_UTIL_H_

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <thread>
#include <vector>

#include "../common/busy_thread.h"
#include "colonsim/nn/net.h"

namespace colonsim::nn::test {

using colonsim::test::BusyThread;

// ------------------------------ random batch --------------------------------
// Owns the arrays a SeqBatch points to.
struct BatchData {
  int B = 0, L = 0;
  std::vector<uint8_t> obs, mask, start;
  std::vector<float> h0, c0;
  std::vector<int32_t> prev, actions;  // [B*L, branches]
  std::vector<double> old_logp, adv, ret;  // [B*L], PPO-shaped loss inputs
  SeqBatch View() const {
    SeqBatch s;
    s.num_seqs = B, s.seq_len = L, s.obs = obs.data(), s.h0 = h0.data(), s.c0 = c0.data();
    s.prev_actions = prev.data(), s.mask = mask.data(), s.episode_start = start.data();
    return s;
  }
};

inline BatchData RandomBatch(const NetShape& sh, const NetConfig& c, int B, int L,
                             uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::normal_distribution<double> nrm(0.0, 1.0);
  BatchData d;
  d.B = B, d.L = L;
  const int N = B * L;
  d.obs.resize(size_t(N) * sh.s0 * sh.s0 * 3);
  for (auto& v : d.obs) v = uint8_t(byte(rng));
  d.mask.assign(N, 1), d.start.assign(N, 0);
  d.h0.resize(size_t(B) * sh.lstm), d.c0.resize(size_t(B) * sh.lstm);
  for (auto& v : d.h0) v = float(0.5 * nrm(rng));
  for (auto& v : d.c0) v = float(0.5 * nrm(rng));
  d.prev.resize(size_t(N) * sh.num_branches), d.actions.resize(d.prev.size());
  for (size_t i = 0; i < d.prev.size(); ++i) {
    const int bs = c.branches[i % sh.num_branches];
    d.prev[i] = std::uniform_int_distribution<int>(-1, bs - 1)(rng);
    d.actions[i] = std::uniform_int_distribution<int>(0, bs - 1)(rng);
  }
  d.old_logp.resize(N), d.adv.resize(N), d.ret.resize(N);
  for (int i = 0; i < N; ++i) {
    d.old_logp[i] = -3.3 + 0.4 * nrm(rng);  // some ratios inside the clip range, some out
    d.adv[i] = nrm(rng);
    d.ret[i] = nrm(rng);
  }
  return d;
}

// ---------------------------- PPO-shaped loss -------------------------------
// mean over real steps of -min(r A, clip(r) A) + 0.5 (v - ret)^2 - 0.01 H,
// r = exp(sum of branch log-probs - old_logp). Fills dlogits/dvalue if given.
template <typename T>
double PpoLoss(const NetConfig& c, const BatchData& d, const T* logits, const T* value,
               T* dlogits, T* dvalue) {
  const double kClip = 0.2, kValue = 0.5, kEntropy = 0.01;
  const int N = d.B * d.L, nb = int(c.branches.size());
  int A = 0;
  for (int b : c.branches) A += b;
  int real = 0;
  for (int i = 0; i < N; ++i) real += d.mask[i];
  double loss = 0;
  std::vector<double> p(A);
  for (int i = 0; i < N; ++i) {
    const T* z = logits + size_t(i) * A;
    double lp = 0, ent = 0;
    for (int br = 0, off = 0; br < nb; off += c.branches[br++]) {
      double mx = -1e300, sum = 0;
      for (int j = 0; j < c.branches[br]; ++j) mx = std::max(mx, double(z[off + j]));
      for (int j = 0; j < c.branches[br]; ++j) sum += std::exp(double(z[off + j]) - mx);
      for (int j = 0; j < c.branches[br]; ++j) {
        p[off + j] = std::exp(double(z[off + j]) - mx) / sum;
        ent -= p[off + j] * std::log(p[off + j]);
      }
      lp += std::log(p[off + d.actions[size_t(i) * nb + br]]);
    }
    const double r = std::exp(lp - d.old_logp[i]), a = d.adv[i];
    const double u = r * a, cl = std::clamp(r, 1 - kClip, 1 + kClip) * a;
    const double m = d.mask[i] ? 1.0 / real : 0.0;
    const double dv = double(value[i]) - d.ret[i];
    loss += m * (-std::min(u, cl) + kValue * dv * dv - kEntropy * ent);
    if (!dlogits) continue;
    const double dlp = u <= cl ? -m * u : 0.0;  // d(-surr)/d logp
    dvalue[i] = T(m * 2 * kValue * dv);
    for (int br = 0, off = 0; br < nb; off += c.branches[br++]) {
      double hb = 0;
      for (int j = 0; j < c.branches[br]; ++j) hb -= p[off + j] * std::log(p[off + j]);
      for (int j = 0; j < c.branches[br]; ++j) {
        const double onehot = j == d.actions[size_t(i) * nb + br] ? 1.0 : 0.0;
        const double dent = -p[off + j] * (std::log(p[off + j]) + hb);
        dlogits[size_t(i) * A + off + j] = T(dlp * (onehot - p[off + j]) - m * kEntropy * dent);
      }
    }
  }
  return loss;
}

// --------------------------- finite differences -----------------------------
// Central difference of f at x[i]; with `kink` a second, halved step must
// agree, else the point straddles a ReLU kink and NaN is returned (skipped).
inline double CentralDiff(const std::function<double()>& f, double* x, double h, bool kink) {
  auto diff = [&](double step) {
    const double x0 = *x;
    *x = x0 + step;
    const double fp = f();
    *x = x0 - step;
    const double fm = f();
    *x = x0;
    return (fp - fm) / (2 * step);
  };
  const double g = diff(h);
  if (kink) {
    const double g2 = diff(h / 2);
    if (std::abs(g - g2) > 1e-7 * std::max(1.0, std::abs(g))) return NAN;
  }
  return g;
}

// |a - b| relative to their size, floored so tiny gradients compare absolutely
inline double RelErr(double a, double b, double floor = 1e-8) {
  return std::abs(a - b) / std::max(floor, std::abs(a) + std::abs(b));
}

}  // namespace colonsim::nn::test

#endif  // COLONSIM_TESTS_NN_NN_TEST_UTIL_H_
