// Per-layer finite-difference checks, in double: each layer's backward must
// match central differences of sum(R * forward(...)) for a random R.
#include "colonsim/nn/layers.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "kernels.h"
#include "nn_test_util.h"

namespace colonsim::nn {
namespace {

using test::CentralDiff;
using test::RelErr;
using Vec = std::vector<double>;

constexpr double kTol = 1e-6;  // double precision, smooth points

Vec Rand(size_t n, std::mt19937_64& rng, double lo = -1, double hi = 1) {
  std::uniform_real_distribution<double> u(lo, hi);
  Vec v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

double Dot(const Vec& a, const Vec& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// checks every entry of x against analytic gradient g for loss f
void ExpectGrad(const char* what, Vec& x, const Vec& g, const std::function<double()>& f,
                bool kink = false) {
  int checked = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double fd = CentralDiff(f, &x[i], 1e-5, kink);
    if (std::isnan(fd)) continue;
    ++checked;
    EXPECT_LT(RelErr(fd, g[i], 1e-5), kTol) << what << "[" << i << "] fd " << fd << " an " << g[i];
  }
  EXPECT_GT(checked, int(x.size() * 0.9)) << what << ": too many kink skips";
}

class NnActTest : public ::testing::TestWithParam<Activation> {};

TEST_P(NnActTest, BiasActMatchesFiniteDifferences) {
  std::mt19937_64 rng(1);
  const int rows = 3, cols = 7;
  Vec x = Rand(rows * cols, rng, -2, 2), b = Rand(cols, rng), r = Rand(rows * cols, rng);
  const Activation act = GetParam();
  auto f = [&] {
    Vec y = x;
    BiasActForward<double>(act, rows, cols, b.data(), y.data(), nullptr);
    return Dot(y, r);
  };
  Vec y = x, z(x.size());
  BiasActForward<double>(act, rows, cols, b.data(), y.data(), z.data());
  Vec d = r;
  ActBackward<double>(act, rows * cols, y.data(), z.data(), d.data());
  Vec db(cols, 0.0);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) db[j] += d[i * cols + j];
  ExpectGrad("x", x, d, f, act == Activation::kRelu);
  ExpectGrad("b", b, db, f, act == Activation::kRelu);
}

INSTANTIATE_TEST_SUITE_P(All, NnActTest,
                         ::testing::Values(Activation::kRelu, Activation::kElu,
                                           Activation::kSwish, Activation::kIdentity));

// conv = im2col + GEMM + bias + act, backward through col2im to the input
TEST(NnConvTest, ForwardBackwardMatchFiniteDifferences) {
  std::mt19937_64 rng(2);
  const ConvGeom g{11, 2, 3, 2, 5};  // 11x11x2 in, 3x3 stride 2 -> 5x5
  const int cout = 4, K = g.patch(), rows = g.p * g.p;
  const Activation act = Activation::kSwish;
  Vec in = Rand(g.side * g.side * g.ch, rng), w = Rand(K * cout, rng), b = Rand(cout, rng);
  Vec r = Rand(rows * cout, rng);
  auto forward = [&](Vec* out, Vec* z) {
    Vec col(rows * K);
    out->assign(rows * cout, 0), z->assign(rows * cout, 0);
    // two blocks of output rows, as the net cuts a sample
    Im2Col<double, double>(g, in.data(), 1.0, 0, 2, col.data());
    Im2Col<double, double>(g, in.data(), 1.0, 2, g.p, col.data() + 2 * g.p * K);
    ConvForward<double>(act, rows, K, cout, col.data(), w.data(), b.data(), out->data(), z->data());
    return col;
  };
  auto f = [&] {
    Vec out, z;
    forward(&out, &z);
    return Dot(out, r);
  };
  Vec out, z;
  Vec col = forward(&out, &z);
  Vec d = r;
  ActBackward<double>(act, rows * cout, out.data(), z.data(), d.data());
  Vec dw(K * cout, 0.0), db(cout, 0.0), dcol(rows * K), din(in.size(), 0.0);
  ConvBackward<double>(rows, K, cout, col.data(), w.data(), d.data(), dw.data(), db.data(),
                       dcol.data());
  Col2ImAdd<double>(g, dcol.data(), 0, 2, din.data());
  Col2ImAdd<double>(g, dcol.data() + 2 * g.p * K, 2, g.p, din.data());
  ExpectGrad("w", w, dw, f);
  ExpectGrad("b", b, db, f);
  ExpectGrad("in", in, din, f);
}

// the first layer reads uint8 pixels scaled to [0, 1]
TEST(NnConvTest, Uint8InputIsScaled) {
  const ConvGeom g{8, 3, 8, 4, 1};
  std::vector<uint8_t> img(8 * 8 * 3);
  for (size_t i = 0; i < img.size(); ++i) img[i] = uint8_t(i % 256);
  std::vector<float> col(g.patch());
  Im2Col<uint8_t, float>(g, img.data(), 1.0f / 255, 0, 1, col.data());
  for (size_t i = 0; i < img.size(); ++i) EXPECT_FLOAT_EQ(col[i], img[i] / 255.0f);
}

// split column / row ranges must add up to the whole layer
TEST(NnLinearTest, SplitRangesMatchFiniteDifferences) {
  std::mt19937_64 rng(3);
  const int n = 3, in = 37, out = 40;
  Vec x = Rand(n * in, rng), w = Rand(in * out, rng), b = Rand(out, rng), r = Rand(n * out, rng);
  auto f = [&] {
    Vec y(n * out);
    LinearForward<double>(Activation::kElu, n, in, out, 0, 16, x.data(), w.data(), b.data(),
                          y.data(), nullptr);
    LinearForward<double>(Activation::kElu, n, in, out, 16, out, x.data(), w.data(), b.data(),
                          y.data(), nullptr);
    return Dot(y, r);
  };
  Vec y(n * out);
  LinearForward<double>(Activation::kElu, n, in, out, 0, out, x.data(), w.data(), b.data(),
                        y.data(), nullptr);
  Vec d = r;
  ActBackward<double>(Activation::kElu, n * out, y.data(), nullptr, d.data());
  Vec dw(in * out, 0.0), dx(n * in, 0.0), db(out, 0.0);
  LinearBackward<double>(n, in, out, 0, 16, x.data(), w.data(), d.data(), dw.data(), dx.data());
  LinearBackward<double>(n, in, out, 16, in, x.data(), w.data(), d.data(), dw.data(), dx.data());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < out; ++j) db[j] += d[i * out + j];
  ExpectGrad("w", w, dw, f);
  ExpectGrad("b", b, db, f);
  ExpectGrad("x", x, dx, f);
}

TEST(NnLstmCellTest, BackwardMatchesFiniteDifferences) {
  std::mt19937_64 rng(4);
  const int rows = 2, H = 5;
  Vec pre = Rand(rows * 4 * H, rng, -2, 2), cprev = Rand(rows * H, rng);
  Vec rh = Rand(rows * H, rng), rc = Rand(rows * H, rng);
  auto f = [&] {
    Vec g = pre, c(rows * H), h(rows * H);
    LstmCellForward<double>(rows, H, g.data(), cprev.data(), c.data(), h.data());
    return Dot(h, rh) + Dot(c, rc);
  };
  Vec g = pre, c(rows * H), h(rows * H);
  LstmCellForward<double>(rows, H, g.data(), cprev.data(), c.data(), h.data());
  Vec dc = rc, dg(rows * 4 * H);
  LstmCellBackward<double>(rows, H, g.data(), cprev.data(), c.data(), rh.data(), dc.data(),
                           dg.data());
  ExpectGrad("gates", pre, dg, f);
  ExpectGrad("c_prev", cprev, dc, f);
}

// the vectorised gate functions against libm, over and beyond the gate range
TEST(NnKernelTest, SigmoidAndTanhMatchLibm) {
  std::vector<float> x(4001), s(x.size()), t(x.size());
  for (size_t i = 0; i < x.size(); ++i) x[i] = -100.0f + 0.05f * float(i);
  SigmoidF(x.data(), s.data(), int(x.size()) - 3);  // a masked tail too
  TanhF(x.data(), t.data(), int(x.size()) - 3);
  for (size_t i = 0; i + 3 < x.size(); ++i) {
    const double es = 1.0 / (1.0 + std::exp(-double(x[i]))), et = std::tanh(double(x[i]));
    ASSERT_LE(std::abs(s[i] - es), 1e-7 + 2e-6 * es) << x[i];
    ASSERT_LE(std::abs(t[i] - et), 3e-7) << x[i];
  }
}

// a checker that cannot fail proves nothing: a wrong gradient must be caught
TEST(NnGradCheckTest, CatchesAWrongGradient) {
  std::mt19937_64 rng(5);
  Vec x = Rand(4, rng), r = Rand(4, rng);
  auto f = [&] {
    Vec y = x;
    BiasActForward<double>(Activation::kSwish, 1, 4, nullptr, y.data(), nullptr);
    return Dot(y, r);
  };
  Vec y = x, z(4), d = r;
  BiasActForward<double>(Activation::kSwish, 1, 4, nullptr, y.data(), z.data());
  ActBackward<double>(Activation::kElu, 4, y.data(), z.data(), d.data());  // wrong derivative
  int bad = 0;
  for (size_t i = 0; i < x.size(); ++i)
    bad += RelErr(CentralDiff(f, &x[i], 1e-5, false), d[i], 1e-5) > kTol;
  EXPECT_GT(bad, 0);
}

}  // namespace
}  // namespace colonsim::nn
