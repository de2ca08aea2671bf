// Whole-network checks: finite differences of a PPO-shaped loss through
// conv, dense, LSTM (several steps, a reset and padding) and heads, in
// double; and the float net's consistency (threads, inference vs training).
#include "colonsim/nn/net.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "colonsim/common/config.h"
#include "colonsim/common/error.h"
#include "colonsim/common/thread_pool.h"
#include "nn_test_util.h"

namespace colonsim::nn {
namespace {

using test::BatchData;
using test::PpoLoss;
using test::RandomBatch;

NetConfig Small(Activation act, bool prev) {
  NetConfig c;
  c.input_size = 36;  // 36 -> 8 -> 3: every layer, tiny
  c.activation = act;
  c.use_prev_action = prev;
  c.hidden = 12;
  c.lstm = 10;
  return c;
}

// 2 sequences of 5: a reset at step 2 of the first, padding at the end of the second
BatchData GradBatch(const NetShape& s, const NetConfig& c) {
  BatchData d = RandomBatch(s, c, 2, 5, 7);
  d.start[2] = 1;
  d.mask[9] = 0;
  return d;
}

// per real sample of `d`: true when the unclipped term r A is the min of
// the PPO objective (it carries the gradient), false when the clipped one is
std::vector<bool> ClipRegimes(const NetConfig& c, const BatchData& d, const double* logits) {
  const double kClip = 0.2;  // as test::PpoLoss
  const int nb = int(c.branches.size());
  int A = 0;
  for (int b : c.branches) A += b;
  std::vector<bool> out;
  for (int i = 0; i < d.B * d.L; ++i) {
    if (!d.mask[i]) continue;
    const double* z = logits + size_t(i) * A;
    double lp = 0;
    for (int br = 0, off = 0; br < nb; off += c.branches[br++]) {
      double mx = -1e300, sum = 0;
      for (int j = 0; j < c.branches[br]; ++j) mx = std::max(mx, z[off + j]);
      for (int j = 0; j < c.branches[br]; ++j) sum += std::exp(z[off + j] - mx);
      lp += z[off + d.actions[size_t(i) * nb + br]] - mx - std::log(sum);
    }
    const double r = std::exp(lp - d.old_logp[i]), a = d.adv[i];
    out.push_back(r * a <= std::clamp(r, 1 - kClip, 1 + kClip) * a);
  }
  return out;
}

struct GradCase {
  Activation act;
  bool prev;
};

class NnNetGradTest : public ::testing::TestWithParam<GradCase> {};

TEST_P(NnNetGradTest, PpoLossGradientMatchesFiniteDifferences) {
  const NetConfig c = Small(GetParam().act, GetParam().prev);
  NetT<double> net(c);
  net.InitParams(3);
  for (auto& t : net.layout())  // larger heads so every path carries gradient
    if (t.name == "pi_w")
      for (size_t i = 0; i < t.size(); ++i) net.params()[t.offset + i] *= 50;
  BatchData d = GradBatch(net.shape(), c);
  const int N = d.B * d.L, A = net.shape().act_dim;
  std::vector<double> logits(N * A), value(N), dl(N * A), dv(N);
  // every evaluation of the loss records which term of each real sample's
  // min(r A, clip(r) A) is active: the clip is the loss's own kink
  std::vector<std::vector<bool>> regimes;
  auto loss = [&] {
    net.TrainForward(d.View(), logits.data(), value.data());
    regimes.push_back(ClipRegimes(c, d, logits.data()));
    return PpoLoss<double>(c, d, logits.data(), value.data(), nullptr, nullptr);
  };
  net.ZeroGrads();
  net.TrainForward(d.View(), logits.data(), value.data());
  PpoLoss<double>(c, d, logits.data(), value.data(), dl.data(), dv.data());
  net.TrainBackward(dl.data(), dv.data());
  const std::vector<double> grad(net.grads(), net.grads() + net.buffer_size());
  // the batch takes both paths of the clipped objective's gradient
  const std::vector<bool> base = ClipRegimes(c, d, logits.data());
  EXPECT_NE(std::count(base.begin(), base.end(), true), 0) << "no sample with the unclipped term active";
  EXPECT_NE(std::count(base.begin(), base.end(), false), 0) << "no sample with the clipped term active";

  std::mt19937_64 rng(11);
  // a point whose +-h steps straddle a clip edge is skipped, found exactly by
  // the regimes; in a ReLU net the activations' kinks are found by the
  // halved step; in a smooth net every other point is compared
  const bool relu = c.activation == Activation::kRelu;
  int checked = 0, skipped_clip = 0, skipped_relu = 0;
  for (const auto& t : net.layout()) {
    std::uniform_int_distribution<size_t> pick(0, t.size() - 1);
    const int count = std::min<int>(t.size(), 40);
    for (int k = 0; k < count; ++k) {
      const size_t i = t.offset + (int(t.size()) <= 40 ? k : pick(rng));
      regimes.clear();
      const double fd = test::CentralDiff(loss, &net.params()[i], 1e-5, relu);
      if (std::any_of(regimes.begin(), regimes.end(), [&](const auto& r) { return r != regimes[0]; })) {
        ++skipped_clip;
        continue;
      }
      if (std::isnan(fd)) {
        ++skipped_relu;
        continue;
      }
      ++checked;
      EXPECT_LT(test::RelErr(fd, grad[i], 1e-6), 1e-5)
          << t.name << "[" << i - t.offset << "] fd " << fd << " analytic " << grad[i];
    }
  }
  EXPECT_LT(skipped_clip + skipped_relu, checked / 20) << "too many points on a kink";
  // the previous-action rows of lstm_w get gradient only when they are inputs
  const auto& lw = net.tensor("lstm_w");
  double prev_rows = 0;
  for (int r = c.hidden; r < c.hidden + net.shape().prev_dim; ++r)
    for (int j = 0; j < lw.cols; ++j) prev_rows += std::abs(grad[lw.offset + r * lw.cols + j]);
  EXPECT_EQ(prev_rows > 0, c.use_prev_action);
}

INSTANTIATE_TEST_SUITE_P(All, NnNetGradTest,
                         ::testing::Values(GradCase{Activation::kRelu, false},
                                           GradCase{Activation::kRelu, true},
                                           GradCase{Activation::kElu, false},
                                           GradCase{Activation::kSwish, true}));

// the reset at step 2 must cut every dependence on steps 0-1 and on h0
TEST(NnNetTest, EpisodeStartCutsTheState) {
  const NetConfig c = Small(Activation::kElu, false);
  Net net(c);
  BatchData d = GradBatch(net.shape(), c);
  const int N = d.B * d.L, A = net.shape().act_dim;
  std::vector<float> l1(N * A), v1(N), l2(N * A), v2(N);
  net.TrainForward(d.View(), l1.data(), v1.data());
  const size_t img = size_t(36) * 36 * 3;
  for (size_t i = 0; i < 2 * img; ++i) d.obs[i] = uint8_t(255 - d.obs[i]);  // steps 0, 1
  for (int j = 0; j < c.lstm; ++j) d.h0[j] += 1.0f;
  net.TrainForward(d.View(), l2.data(), v2.data());
  EXPECT_NE(l1[0], l2[0]);
  for (int s = 2; s < 5; ++s) {
    EXPECT_EQ(v1[s], v2[s]) << "step " << s;
    for (int j = 0; j < A; ++j) EXPECT_EQ(l1[s * A + j], l2[s * A + j]);
  }
}

// a padded step holds the state and its output gradient is ignored
TEST(NnNetTest, PaddingHoldsStateAndIsIgnored) {
  const NetConfig c = Small(Activation::kRelu, false);
  Net net(c);
  BatchData d = GradBatch(net.shape(), c);
  const int N = d.B * d.L, A = net.shape().act_dim;
  std::vector<float> l(N * A), v(N), dl(N * A), dv(N);
  net.TrainForward(d.View(), l.data(), v.data());
  EXPECT_EQ(v[8], v[9]);  // same state, same value
  PpoLoss<float>(c, d, l.data(), v.data(), dl.data(), dv.data());
  net.ZeroGrads();
  net.TrainBackward(dl.data(), dv.data());
  std::vector<float> g1(net.grads(), net.grads() + net.buffer_size());
  dv[9] = 123, dl[9 * A] = -7;
  net.ZeroGrads();
  net.TrainBackward(dl.data(), dv.data());
  for (size_t i = 0; i < g1.size(); ++i) ASSERT_EQ(g1[i], net.grads()[i]) << i;
}

// float (direct AVX-512 conv kernels) and double (im2col + GEMM) nets with
// the same weights agree; 84 exercises every kernel block width
class NnFloatDoubleTest : public ::testing::TestWithParam<int> {};

TEST_P(NnFloatDoubleTest, FloatMatchesDouble) {
  NetConfig c = Small(Activation::kSwish, true);
  c.input_size = GetParam();
  Net f(c);
  NetT<double> d(c);
  for (size_t i = 0; i < f.buffer_size(); ++i) d.params()[i] = f.params()[i];
  BatchData b = GradBatch(f.shape(), c);
  const int N = b.B * b.L, A = f.shape().act_dim;
  std::vector<float> lf(N * A), vf(N), dlf(N * A), dvf(N);
  std::vector<double> ld(N * A), vd(N), dld(N * A), dvd(N);
  f.TrainForward(b.View(), lf.data(), vf.data());
  d.TrainForward(b.View(), ld.data(), vd.data());
  for (int i = 0; i < N * A; ++i) EXPECT_NEAR(lf[i], ld[i], 1e-5);
  PpoLoss<double>(c, b, ld.data(), vd.data(), dld.data(), dvd.data());
  for (int i = 0; i < N * A; ++i) dlf[i] = float(dld[i]);
  for (int i = 0; i < N; ++i) dvf[i] = float(dvd[i]);
  f.ZeroGrads(), d.ZeroGrads();
  f.TrainBackward(dlf.data(), dvf.data());
  d.TrainBackward(dld.data(), dvd.data());
  double num = 0, den = 0;
  for (size_t i = 0; i < f.buffer_size(); ++i) {
    num += std::pow(f.grads()[i] - d.grads()[i], 2);
    den += std::pow(d.grads()[i], 2);
  }
  EXPECT_LT(std::sqrt(num / den), 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Sizes, NnFloatDoubleTest, ::testing::Values(36, 84, 128));

// two threads compute what one does (sums in another order only)
TEST(NnNetTest, TwoThreadsMatchOne) {
  NetConfig c;
  c.input_size = 84;
  Net a(c, 1), b(c, 2);
  BatchData d = RandomBatch(a.shape(), c, 2, 3, 5);
  d.start[4] = 1;
  const int N = 6, A = a.shape().act_dim;
  std::vector<float> la(N * A), va(N), lb(N * A), vb(N), dl(N * A), dv(N);
  a.TrainForward(d.View(), la.data(), va.data());
  b.TrainForward(d.View(), lb.data(), vb.data());
  for (int i = 0; i < N * A; ++i) EXPECT_NEAR(la[i], lb[i], 1e-6);
  PpoLoss<float>(c, d, la.data(), va.data(), dl.data(), dv.data());
  a.ZeroGrads(), b.ZeroGrads();
  a.TrainBackward(dl.data(), dv.data());
  b.TrainBackward(dl.data(), dv.data());
  for (size_t i = 0; i < a.buffer_size(); ++i)
    ASSERT_NEAR(a.grads()[i], b.grads()[i], 1e-6 + 1e-4 * std::abs(a.grads()[i])) << i;
  // batch 1 on 2 threads splits one image
  std::vector<float> h(c.lstm), cc(c.lstm), h2(c.lstm), c2(c.lstm);
  SeqBatch one = d.View();
  one.num_seqs = 1, one.seq_len = 1;
  a.Infer(one, la.data(), va.data(), h.data(), cc.data());
  b.Infer(one, lb.data(), vb.data(), h2.data(), c2.data());
  for (int j = 0; j < A; ++j) EXPECT_NEAR(la[j], lb[j], 1e-6);
}

// whichever thread runs which samples, the gradient is the same to the bit:
// a resumed training run must give the uninterrupted run's curve. A busy
// thread beside the pool shuffles which worker gets which samples.
TEST(NnNetTest, TwoThreadGradientsAreTheSameEveryRun) {
  NetConfig c;
  c.input_size = 84;
  Net net(c, 2);
  BatchData d = RandomBatch(net.shape(), c, 2, 8, 11);
  const int N = 16, A = net.shape().act_dim;
  std::vector<float> l(N * A), v(N), dl(N * A), dv(N);
  auto grads = [&] {
    net.TrainForward(d.View(), l.data(), v.data());
    PpoLoss<float>(c, d, l.data(), v.data(), dl.data(), dv.data());
    net.ZeroGrads();
    net.TrainBackward(dl.data(), dv.data());
    return std::vector<float>(net.grads(), net.grads() + net.buffer_size());
  };
  const std::vector<float> first = grads();
  int differing_runs = 0;
  {
    test::BusyThread busy;
    for (int run = 0; run < 40; ++run) differing_runs += grads() != first;
  }
  EXPECT_EQ(differing_runs, 0);
}

// a net on a shared pool (as in training) computes a private pool's bits,
// also with the pool used for other work in between
TEST(NnNetTest, SharedPoolGivesThePrivatePoolsBits) {
  NetConfig c;
  c.input_size = 84;
  ThreadPool pool(2);
  Net own(c, 2), shared(c, pool);
  EXPECT_EQ(shared.pool(), &pool);
  EXPECT_EQ(shared.num_threads(), 2);
  BatchData d = RandomBatch(own.shape(), c, 2, 8, 13);
  const int N = 16, A = own.shape().act_dim;
  auto run = [&](Net& net) {
    std::vector<float> l(N * A), v(N), dl(N * A), dv(N);
    net.TrainForward(d.View(), l.data(), v.data());
    PpoLoss<float>(c, d, l.data(), v.data(), dl.data(), dv.data());
    net.ZeroGrads();
    net.TrainBackward(dl.data(), dv.data());
    l.insert(l.end(), net.grads(), net.grads() + net.buffer_size());
    return l;
  };
  const std::vector<float> expected = run(own);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(run(shared), expected) << k;
    pool.RunOnEach([](int) {});
  }
  shared.set_pool(nullptr);  // back to a private pool of one
  EXPECT_EQ(shared.num_threads(), 1);
  EXPECT_NE(shared.pool(), &pool);
}

// N envs stepped one at a time follow the same path as one training sequence
TEST(NnNetTest, InferStepsMatchTrainForward) {
  const NetConfig c = Small(Activation::kRelu, true);
  Net net(c, 2);
  const int B = 3, L = 4, H = c.lstm, A = net.shape().act_dim;
  BatchData d = RandomBatch(net.shape(), c, B, L, 9);
  std::vector<float> lt(B * L * A), vt(B * L);
  net.TrainForward(d.View(), lt.data(), vt.data());
  net.ReserveInference(B);
  std::vector<float> h = d.h0, cs = d.c0, li(B * A), vi(B);
  std::vector<uint8_t> obs(size_t(B) * 36 * 36 * 3);
  std::vector<int32_t> prev(B * 3);
  for (int t = 0; t < L; ++t) {
    for (int b = 0; b < B; ++b) {
      std::copy_n(&d.obs[size_t(b * L + t) * 36 * 36 * 3], 36 * 36 * 3, &obs[size_t(b) * 36 * 36 * 3]);
      std::copy_n(&d.prev[(b * L + t) * 3], 3, &prev[b * 3]);
    }
    SeqBatch in;
    in.num_seqs = B, in.obs = obs.data(), in.h0 = h.data(), in.c0 = cs.data();
    in.prev_actions = prev.data();
    net.Infer(in, li.data(), vi.data(), h.data(), cs.data());  // state updated in place
    for (int b = 0; b < B; ++b) {
      EXPECT_NEAR(vi[b], vt[b * L + t], 1e-5);
      for (int j = 0; j < A; ++j) EXPECT_NEAR(li[b * A + j], lt[(b * L + t) * A + j], 1e-5);
    }
  }
  (void)H;
}

TEST(NnNetTest, PaperSizes) {
  NetConfig c;  // 128x128, 128 dense, 128 LSTM, 3x3 actions
  Net net(c);
  EXPECT_EQ(net.shape().flat, 6272);
  // PyTorch's 947,642 counts a second LSTM bias (b_hh) that adds nothing
  EXPECT_EQ(net.num_params(), 947642u - 512u);
  c.input_size = 84;
  Net small(c);
  EXPECT_EQ(small.shape().flat, 2592);
  BatchData d = RandomBatch(small.shape(), c, 1, 1, 1);
  std::vector<float> l(9), v(1);
  small.Infer(d.View(), l.data(), v.data(), nullptr, nullptr);
  EXPECT_TRUE(std::isfinite(v[0]));
}

TEST(NnNetTest, ConfigIsStrict) {
  auto cfg = Config::LoadString("input_size: 84\nactivation: swish\nuse_prev_action: true\n", "t");
  NetConfig c = FromConfig(cfg);
  EXPECT_EQ(c.input_size, 84);
  EXPECT_EQ(c.activation, Activation::kSwish);
  EXPECT_TRUE(c.use_prev_action);
  EXPECT_THROW(FromConfig(Config::LoadString("activation: tanh\n", "t")), Error);
  EXPECT_THROW(FromConfig(Config::LoadString("input_size: 20\n", "t")), Error);
  // the learner and the policy runner take the task's three branches of three actions only
  NetConfig two_branches;
  two_branches.branches = {3, 3};
  EXPECT_THROW(two_branches.Validate("t"), Error);
  EXPECT_THROW(Net{two_branches}, Error);
  NetConfig bad;
  bad.use_prev_action = true;
  Net net(bad);
  BatchData d = RandomBatch(net.shape(), bad, 1, 1, 1);
  SeqBatch in = d.View();
  in.prev_actions = nullptr;
  std::vector<float> l(9), v(1);
  EXPECT_THROW(net.Infer(in, l.data(), v.data(), nullptr, nullptr), Error);
}

}  // namespace
}  // namespace colonsim::nn
