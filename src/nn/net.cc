#include "colonsim/nn/net.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <type_traits>

#include "colonsim/common/error.h"
#include "colonsim/nn/kernels.h"
#include "colonsim/nn/layers.h"
#include "colonsim/nn/thread_pool.h"

namespace colonsim::nn {

namespace {

// tensor ids, in ParamLayout order
enum : int { kC1W, kC1B, kC2W, kC2B, kFcW, kFcB, kLW, kLB, kPiW, kPiB, kVW, kVB };

// conv work is cut into blocks of about this many output positions, so one
// block's im2col (and Eigen's packing of it) stays in L2 and on the stack
constexpr int kBlockPositions = 128;

template <typename V>
void Grow(V& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// thread t's share [lo, hi) of n items
inline std::pair<int, int> Split(int n, int t, int nt) {
  return {static_cast<int>(int64_t(n) * t / nt), static_cast<int>(int64_t(n) * (t + 1) / nt)};
}
// the same in whole 16-column units (aligned, vector-friendly column blocks)
inline std::pair<int, int> SplitCols(int n, int t, int nt) {
  int units = (n + 15) / 16;
  auto [u0, u1] = Split(units, t, nt);
  return {std::min(n, u0 * 16), std::min(n, u1 * 16)};
}

// float nets on AVX-512 run the convs with the direct kernels (nn/kernels.h)
template <typename T>
bool DirectConv() {
  return std::is_same_v<T, float> && HaveDirectConvKernels();
}

}  // namespace

std::vector<TensorInfo> ParamLayout(const NetConfig& c) {
  NetShape s = ComputeShape(c);
  std::vector<TensorInfo> t = {
      {"conv1_w", 0, s.k1, kConv1Out},  {"conv1_b", 0, 1, kConv1Out},
      {"conv2_w", 0, s.k2, kConv2Out},  {"conv2_b", 0, 1, kConv2Out},
      {"fc_w", 0, s.flat, s.hidden},    {"fc_b", 0, 1, s.hidden},
      {"lstm_w", 0, s.lstm_in + s.lstm, 4 * s.lstm}, {"lstm_b", 0, 1, 4 * s.lstm},
      {"pi_w", 0, s.lstm, s.act_dim},   {"pi_b", 0, 1, s.act_dim},
      {"v_w", 0, s.lstm, 1},            {"v_b", 0, 1, 1}};
  size_t off = 0;
  for (auto& x : t) {
    x.offset = off;
    off += (x.size() + 15) / 16 * 16;
  }
  return t;
}

// ------------------------------- workspace ----------------------------------
// Every buffer the forward caches and the backward uses, grown on demand and
// reused: steady-state steps allocate nothing.
template <typename T>
struct NetT<T>::Workspace {
  int B = 0, L = 0, N = 0;
  const uint8_t* obs = nullptr;
  std::vector<uint8_t> mask, start;        // [N]
  std::vector<int32_t> prev;               // [N, branches]
  std::vector<T> a1, z1;                   // [N, p1*p1*16] conv1 output (z: swish only)
  std::vector<T> a2, z2;                   // [N, flat] conv2 output
  std::vector<T> a3, z3;                   // [N, hidden] dense output
  std::vector<T> gates;                    // [N, 4H] activated gates
  std::vector<T> hp, cp, hs, cs;           // [N, H] state before / after each step
  std::vector<T> h0, c0;                   // [B, H]
  std::vector<T> dl, dv, dhs, da3, da2, dgates;  // backward, shaped as above
  std::vector<T> dh_next, dc_next, dhp;    // [B, H]
  struct Thread {
    std::vector<T> col, dcol, da1, dw1, db1, dw2, db2;
    std::vector<float> img;  // the sample's pixels as floats (direct conv1 kernels)
  };
  std::vector<Thread> th;

  void Reserve(const NetShape& s, bool swish, int n, int b, int nt, bool train) {
    const size_t A1 = size_t(s.p1) * s.p1 * kConv1Out, H = s.lstm;
    Grow(mask, n), Grow(start, n), Grow(prev, size_t(n) * s.num_branches);
    Grow(a1, n * A1), Grow(a2, size_t(n) * s.flat), Grow(a3, size_t(n) * s.hidden);
    if (swish) Grow(z1, n * A1), Grow(z2, size_t(n) * s.flat), Grow(z3, size_t(n) * s.hidden);
    Grow(gates, n * 4 * H), Grow(hp, n * H), Grow(cp, n * H), Grow(hs, n * H), Grow(cs, n * H);
    Grow(h0, b * H), Grow(c0, b * H);
    if (th.size() < size_t(nt)) th.resize(nt);
    const size_t col = std::max<size_t>(size_t(kBlockPositions + s.p1) * s.k1,
                                        size_t(kBlockPositions + s.p2) * s.k2);
    for (auto& t : th) Grow(t.col, col), Grow(t.img, size_t(s.s0) * s.s0 * kInChannels);
    if (!train) return;
    Grow(dl, size_t(n) * s.act_dim), Grow(dv, n), Grow(dhs, n * H);
    Grow(da3, size_t(n) * s.hidden), Grow(da2, size_t(n) * s.flat), Grow(dgates, n * 4 * H);
    Grow(dh_next, b * H), Grow(dc_next, b * H), Grow(dhp, b * H);
    for (auto& t : th) {
      Grow(t.dcol, col), Grow(t.da1, A1);
      Grow(t.dw1, size_t(s.k1) * kConv1Out), Grow(t.db1, kConv1Out);
      Grow(t.dw2, size_t(s.k2) * kConv2Out), Grow(t.db2, kConv2Out);
    }
  }
};

// --------------------------------- setup ------------------------------------

template <typename T>
NetT<T>::NetT(const NetConfig& config, int num_threads)
    : config_(config),
      shape_(ComputeShape(config)),
      layout_(ParamLayout(config)),
      infer_ws_(std::make_unique<Workspace>()),
      train_ws_(std::make_unique<Workspace>()) {
  const auto& last = layout_.back();
  params_.assign((last.offset + last.size() + 15) / 16 * 16, T(0));
  grads_.assign(params_.size(), T(0));
  set_num_threads(num_threads);
  InitParams(1);
}

template <typename T>
NetT<T>::~NetT() = default;

template <typename T>
size_t NetT<T>::num_params() const {
  size_t n = 0;
  for (const auto& t : layout_) n += t.size();
  return n;
}

template <typename T>
const TensorInfo& NetT<T>::tensor(const std::string& name) const {
  for (const auto& t : layout_)
    if (t.name == name) return t;
  throw Error("nn: no parameter tensor '" + name + "' (see ParamLayout in nn/net.h)");
}

template <typename T>
void NetT<T>::set_num_threads(int n) {
  if (n < 1 || n > 8)
    throw Error("nn: num_threads " + std::to_string(n) + " is outside [1, 8] (use 1 or 2 here)");
  num_threads_ = n;
  pool_ = std::make_unique<ThreadPool>(n);
}

template <typename T>
void NetT<T>::InitParams(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::fill(params_.begin(), params_.end(), T(0));
  auto normal = [&](int id, double std) {
    std::normal_distribution<double> d(0.0, std);
    T* p = params_.data() + layout_[id].offset;
    for (size_t i = 0; i < layout_[id].size(); ++i) p[i] = T(d(rng));
  };
  normal(kC1W, std::sqrt(2.0 / shape_.k1));
  normal(kC2W, std::sqrt(2.0 / shape_.k2));
  normal(kFcW, std::sqrt(2.0 / shape_.flat));
  const int H = shape_.lstm;
  std::uniform_real_distribution<double> u(-1.0 / std::sqrt(H), 1.0 / std::sqrt(H));
  T* lw = params_.data() + layout_[kLW].offset;
  for (size_t i = 0; i < layout_[kLW].size(); ++i) lw[i] = T(u(rng));
  T* lb = params_.data() + layout_[kLB].offset;
  for (int j = H; j < 2 * H; ++j) lb[j] = T(1);  // forget gate open at the start
  normal(kPiW, 0.01);  // near-uniform initial policy
  normal(kVW, std::sqrt(1.0 / H));
}

template <typename T>
void NetT<T>::ZeroGrads() {
  std::fill(grads_.begin(), grads_.end(), T(0));
}

template <typename T>
void NetT<T>::ReserveInference(int max_n) {
  infer_ws_->Reserve(shape_, config_.activation == Activation::kSwish, max_n, max_n,
                     num_threads_, false);
}

// -------------------------------- forward -----------------------------------

template <typename T>
void NetT<T>::Infer(const SeqBatch& in, T* logits, T* value, T* h_out, T* c_out) {
  if (in.seq_len != 1)
    throw Error("nn: Infer takes one step per env (seq_len 1); use TrainForward for sequences");
  Workspace& ws = *infer_ws_;
  Forward(in, ws, logits, value);
  const size_t H = shape_.lstm;
  for (int b = 0; b < ws.B; ++b) {
    if (h_out) std::memcpy(h_out + b * H, &ws.hs[b * H], sizeof(T) * H);
    if (c_out) std::memcpy(c_out + b * H, &ws.cs[b * H], sizeof(T) * H);
  }
}

template <typename T>
void NetT<T>::TrainForward(const SeqBatch& in, T* logits, T* value) {
  Forward(in, *train_ws_, logits, value);
}

template <typename T>
void NetT<T>::Forward(const SeqBatch& in, Workspace& ws, T* logits, T* value) {
  const NetShape& s = shape_;
  if (in.num_seqs < 1 || in.seq_len < 1 || !in.obs)
    throw Error("nn: empty batch (num_seqs, seq_len >= 1 and obs are required)");
  if (config_.use_prev_action && !in.prev_actions)
    throw Error("nn: this net takes previous actions (use_prev_action) but none were given");
  ws.B = in.num_seqs, ws.L = in.seq_len, ws.N = ws.B * ws.L;
  const int N = ws.N, H = s.lstm;
  ws.Reserve(s, config_.activation == Activation::kSwish, N, ws.B, num_threads_,
             &ws == train_ws_.get());
  ws.obs = in.obs;
  for (int i = 0; i < N; ++i) {
    ws.mask[i] = in.mask ? in.mask[i] != 0 : 1;
    ws.start[i] = in.episode_start ? in.episode_start[i] != 0 : 0;
  }
  if (in.prev_actions && config_.use_prev_action)
    std::copy(in.prev_actions, in.prev_actions + size_t(N) * s.num_branches, ws.prev.begin());
  for (size_t i = 0; i < size_t(ws.B) * H; ++i) {
    ws.h0[i] = in.h0 ? T(in.h0[i]) : T(0);
    ws.c0[i] = in.c0 ? T(in.c0[i]) : T(0);
  }
  Encode(ws, N);
  Recur(ws);
  // heads: logits = hs pi_w + pi_b, value = hs v_w + v_b
  CMapR<T> hs(ws.hs.data(), N, H);
  MapR<T> lg(logits, N, s.act_dim);
  lg.noalias() = hs * CMapR<T>(P(kPiW), H, s.act_dim);
  lg.rowwise() += Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>(P(kPiB), s.act_dim);
  Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>> v(value, N);
  v.noalias() = hs * Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>>(P(kVW), H);
  v.array() += *P(kVB);
}

// conv1 -> conv2 -> dense -> LSTM input projection, the batch split over threads
template <typename T>
void NetT<T>::Encode(Workspace& ws, int N) {
  const NetShape& s = shape_;
  const Activation act = config_.activation;
  const bool sw = act == Activation::kSwish;
  const ConvGeom g1{s.s0, kInChannels, kConv1K, kConv1Stride, s.p1};
  const ConvGeom g2{s.p1, kConv1Out, kConv2K, kConv2Stride, s.p2};
  const int r1 = std::max(1, kBlockPositions / s.p1), r2 = std::max(1, kBlockPositions / s.p2);
  const int nb1 = (s.p1 + r1 - 1) / r1, nb2 = (s.p2 + r2 - 1) / r2;
  const size_t A0 = size_t(s.s0) * s.s0 * kInChannels, A1 = size_t(s.p1) * s.p1 * kConv1Out;
  const int H4 = 4 * s.lstm;
  // output rows y0..y1 of sample n, on thread t
  auto conv1 = [&](int t, int n, int y0, int y1) {
    const size_t o = n * A1 + size_t(y0) * s.p1 * kConv1Out;
    if constexpr (std::is_same_v<T, float>) {
      if (DirectConv<T>()) {
        float* img = ws.th[t].img.data();
        PixelsToFloat(ws.obs + n * A0, s.s0, y0 * kConv1Stride, (y1 - 1) * kConv1Stride + kConv1K,
                      img);
        Conv1ForwardDirect(img, s.s0, s.p1, P(kC1W), P(kC1B), y0, y1, &ws.a1[o]);
        BiasActForward<T>(act, (y1 - y0) * s.p1, kConv1Out, nullptr, &ws.a1[o],
                          sw ? &ws.z1[o] : nullptr);
        return;
      }
    }
    T* col = ws.th[t].col.data();
    Im2Col<uint8_t, T>(g1, ws.obs + n * A0, T(1) / T(255), y0, y1, col);
    ConvForward<T>(act, (y1 - y0) * s.p1, s.k1, kConv1Out, col, P(kC1W), P(kC1B), &ws.a1[o],
                   sw ? &ws.z1[o] : nullptr);
  };
  auto conv2 = [&](int t, int n, int y0, int y1) {
    const size_t o = size_t(n) * s.flat + size_t(y0) * s.p2 * kConv2Out;
    if constexpr (std::is_same_v<T, float>) {
      if (DirectConv<T>()) {
        Conv2ForwardDirect(&ws.a1[n * A1], s.p1, s.p2, P(kC2W), P(kC2B), y0, y1, &ws.a2[o]);
        BiasActForward<T>(act, (y1 - y0) * s.p2, kConv2Out, nullptr, &ws.a2[o],
                          sw ? &ws.z2[o] : nullptr);
        return;
      }
    }
    T* col = ws.th[t].col.data();
    Im2Col<T, T>(g2, &ws.a1[n * A1], T(1), y0, y1, col);
    ConvForward<T>(act, (y1 - y0) * s.p2, s.k2, kConv2Out, col, P(kC2W), P(kC2B), &ws.a2[o],
                   sw ? &ws.z2[o] : nullptr);
  };
  // few syncs: a busy machine can deschedule a thread for a whole time slice
  const bool split_gates = N >= 8;
  const int nt = pool_->size();
  pool_->Run([&](int t) {
    if (N >= nt) {  // whole samples per thread: conv2 reads only this thread's conv1
      auto [n0, n1] = Split(N, t, nt);
      for (int n = n0; n < n1; ++n) {
        for (int y0 = 0; y0 < s.p1; y0 += r1) conv1(t, n, y0, std::min(s.p1, y0 + r1));
        for (int y0 = 0; y0 < s.p2; y0 += r2) conv2(t, n, y0, std::min(s.p2, y0 + r2));
      }
    } else {  // fewer samples than threads: split rows, sync between the layers
      auto [lo1, hi1] = Split(N * nb1, t, nt);
      for (int task = lo1; task < hi1; ++task) {
        const int n = task / nb1, y0 = (task % nb1) * r1;
        conv1(t, n, y0, std::min(s.p1, y0 + r1));
      }
      pool_->Barrier();
      auto [lo2, hi2] = Split(N * nb2, t, nt);
      for (int task = lo2; task < hi2; ++task) {
        const int n = task / nb2, y0 = (task % nb2) * r2;
        conv2(t, n, y0, std::min(s.p2, y0 + r2));
      }
    }
    pool_->Barrier();
    auto [c0, c1] = SplitCols(s.hidden, t, nt);
    LinearForward<T>(act, N, s.flat, s.hidden, c0, c1, ws.a2.data(), P(kFcW), P(kFcB),
                     ws.a3.data(), sw ? ws.z3.data() : nullptr);
    if (split_gates) {
      pool_->Barrier();
      auto [g0, g1c] = SplitCols(H4, t, nt);
      LinearForward<T>(Activation::kIdentity, N, s.hidden, H4, g0, g1c, ws.a3.data(), P(kLW),
                       P(kLB), ws.gates.data(), nullptr);
    }
  });
  if (!split_gates)
    LinearForward<T>(Activation::kIdentity, N, s.hidden, H4, 0, H4, ws.a3.data(), P(kLW),
                     P(kLB), ws.gates.data(), nullptr);
}

// the LSTM through time: every sequence advances one step per iteration
template <typename T>
void NetT<T>::Recur(Workspace& ws) {
  const NetShape& s = shape_;
  const int B = ws.B, L = ws.L, H = s.lstm, H4 = 4 * H;
  if (config_.use_prev_action) {  // one-hot rows of lstm_w, added without a GEMM
    for (int n = 0; n < ws.N; ++n) {
      for (int br = 0, off = 0; br < s.num_branches; off += config_.branches[br++]) {
        const int a = ws.prev[n * s.num_branches + br];
        if (a < 0) continue;
        if (a >= config_.branches[br])
          throw Error("nn: previous action " + std::to_string(a) + " is outside branch " +
                      std::to_string(br) + " (actions are 0..size-1, -1 for none)");
        const T* w = P(kLW) + size_t(s.hidden + off + a) * H4;
        T* g = &ws.gates[size_t(n) * H4];
        for (int j = 0; j < H4; ++j) g[j] += w[j];
      }
    }
  }
  CMapR<T> wh(P(kLW) + size_t(s.lstm_in) * H4, H, H4);
  for (int t = 0; t < L; ++t) {
    for (int b = 0; b < B; ++b) {  // the state before step t, reset at episode starts
      const int n = b * L + t;
      T* hp = &ws.hp[size_t(n) * H];
      T* cp = &ws.cp[size_t(n) * H];
      if (ws.start[n]) {
        std::fill(hp, hp + H, T(0)), std::fill(cp, cp + H, T(0));
      } else {
        const T* hsrc = t == 0 ? &ws.h0[size_t(b) * H] : &ws.hs[size_t(n - 1) * H];
        const T* csrc = t == 0 ? &ws.c0[size_t(b) * H] : &ws.cs[size_t(n - 1) * H];
        std::memcpy(hp, hsrc, sizeof(T) * H), std::memcpy(cp, csrc, sizeof(T) * H);
      }
    }
    bool done = false;
    if constexpr (std::is_same_v<T, float>) {  // no packing, no allocation
      if (DirectConv<T>() && B <= 64 && H4 % 16 == 0) {
        LinearNoPack(B, H, H4, 0, H4, &ws.hp[size_t(t) * H], L * H, wh.data(),
                     &ws.gates[size_t(t) * H4], L * H4, true);
        done = true;
      }
    }
    if (!done) {
      MapRS<T>(&ws.gates[size_t(t) * H4], B, H4, Eigen::OuterStride<>(L * H4)).noalias() +=
          CMapRS<T>(&ws.hp[size_t(t) * H], B, H, Eigen::OuterStride<>(L * H)) * wh;
    }
    for (int b = 0; b < B; ++b) {
      const size_t n = size_t(b) * L + t;
      if (ws.mask[n]) {
        LstmCellForward<T>(1, H, &ws.gates[n * H4], &ws.cp[n * H], &ws.cs[n * H], &ws.hs[n * H]);
      } else {  // padding holds the state
        std::memcpy(&ws.hs[n * H], &ws.hp[n * H], sizeof(T) * H);
        std::memcpy(&ws.cs[n * H], &ws.cp[n * H], sizeof(T) * H);
      }
    }
  }
}

// -------------------------------- backward ----------------------------------

template <typename T>
void NetT<T>::TrainBackward(const T* dlogits, const T* dvalue) {
  Workspace& ws = *train_ws_;
  if (ws.N == 0) throw Error("nn: TrainBackward needs a TrainForward first");
  const NetShape& s = shape_;
  const int N = ws.N, B = ws.B, L = ws.L, H = s.lstm, H4 = 4 * H, A = s.act_dim;
  // heads, padded steps masked out
  for (int n = 0; n < N; ++n) {
    const T m = ws.mask[n] ? T(1) : T(0);
    for (int j = 0; j < A; ++j) ws.dl[size_t(n) * A + j] = m * dlogits[size_t(n) * A + j];
    ws.dv[n] = m * dvalue[n];
  }
  CMapR<T> dl(ws.dl.data(), N, A), hs(ws.hs.data(), N, H);
  Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, 1>> dv(ws.dv.data(), N);
  MapR<T>(G(kPiW), H, A).noalias() += hs.transpose() * dl;
  Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>(G(kPiB), A) += dl.colwise().sum();
  Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>(G(kVW), H).noalias() += hs.transpose() * dv;
  *G(kVB) += dv.sum();
  MapR<T> dhs(ws.dhs.data(), N, H);
  dhs.noalias() = dl * CMapR<T>(P(kPiW), H, A).transpose();
  dhs.noalias() += dv * Eigen::Map<const Eigen::Matrix<T, 1, Eigen::Dynamic>>(P(kVW), H);

  // LSTM through time, last step first; dh_next/dc_next carry dLoss/d state
  std::fill_n(ws.dh_next.begin(), size_t(B) * H, T(0));
  std::fill_n(ws.dc_next.begin(), size_t(B) * H, T(0));
  CMapR<T> wh(P(kLW) + size_t(s.lstm_in) * H4, H, H4);
  for (int t = L - 1; t >= 0; --t) {
    for (int b = 0; b < B; ++b) {
      const size_t n = size_t(b) * L + t;
      T* dh = &ws.dh_next[size_t(b) * H];
      for (int j = 0; j < H; ++j) dh[j] += ws.dhs[n * H + j];
      if (ws.mask[n]) {
        LstmCellBackward<T>(1, H, &ws.gates[n * H4], &ws.cp[n * H], &ws.cs[n * H], dh,
                            &ws.dc_next[size_t(b) * H], &ws.dgates[n * H4]);
      } else {
        std::fill_n(&ws.dgates[n * H4], H4, T(0));
      }
    }
    MapR<T>(ws.dhp.data(), B, H).noalias() =
        CMapRS<T>(&ws.dgates[size_t(t) * H4], B, H4, Eigen::OuterStride<>(L * H4)) *
        wh.transpose();
    for (int b = 0; b < B; ++b) {
      const size_t n = size_t(b) * L + t;
      T* dh = &ws.dh_next[size_t(b) * H];
      if (ws.mask[n]) std::memcpy(dh, &ws.dhp[size_t(b) * H], sizeof(T) * H);
      if (ws.start[n]) {  // the reset state is a constant: the gradient stops
        std::fill_n(dh, H, T(0));
        std::fill_n(&ws.dc_next[size_t(b) * H], H, T(0));
      }
    }
  }
  // LSTM parameters: dense input rows, one-hot rows, recurrent rows, bias
  CMapR<T> dg(ws.dgates.data(), N, H4);
  LinearBackward<T>(N, s.hidden, H4, 0, s.hidden, ws.a3.data(), P(kLW), ws.dgates.data(),
                    G(kLW), ws.da3.data());
  LinearBackward<T>(N, H, H4, 0, H, ws.hp.data(), P(kLW) + size_t(s.lstm_in) * H4,
                    ws.dgates.data(), G(kLW) + size_t(s.lstm_in) * H4, nullptr);
  Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>(G(kLB), H4) += dg.colwise().sum();
  if (config_.use_prev_action) {
    for (int n = 0; n < N; ++n) {
      for (int br = 0, off = 0; br < s.num_branches; off += config_.branches[br++]) {
        const int a = ws.prev[n * s.num_branches + br];
        if (a < 0) continue;
        T* gw = G(kLW) + size_t(s.hidden + off + a) * H4;
        for (int j = 0; j < H4; ++j) gw[j] += ws.dgates[size_t(n) * H4 + j];
      }
    }
  }
  BackwardEncoder(ws);
}

// dense -> conv2 -> conv1 backward; conv weight gradients per thread, summed
template <typename T>
void NetT<T>::BackwardEncoder(Workspace& ws) {
  const NetShape& s = shape_;
  const Activation act = config_.activation;
  const bool sw = act == Activation::kSwish;
  const int N = ws.N;
  const ConvGeom g1{s.s0, kInChannels, kConv1K, kConv1Stride, s.p1};
  const ConvGeom g2{s.p1, kConv1Out, kConv2K, kConv2Stride, s.p2};
  const int r1 = std::max(1, kBlockPositions / s.p1), r2 = std::max(1, kBlockPositions / s.p2);
  const size_t A0 = size_t(s.s0) * s.s0 * kInChannels, A1 = size_t(s.p1) * s.p1 * kConv1Out;
  // dense: dz3 = da3 * act'(.), then the bias gradient
  ActBackward<T>(act, N * s.hidden, ws.a3.data(), sw ? ws.z3.data() : nullptr, ws.da3.data());
  Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>(G(kFcB), s.hidden) +=
      CMapR<T>(ws.da3.data(), N, s.hidden).colwise().sum();
  const int nt = pool_->size();
  pool_->Run([&](int t) {
    auto [k0, k1] = SplitCols(s.flat, t, nt);
    LinearBackward<T>(N, s.flat, s.hidden, k0, k1, ws.a2.data(), P(kFcW), ws.da3.data(),
                      G(kFcW), ws.da2.data());
    auto& th = ws.th[t];
    T *dw1 = G(kC1W), *db1 = G(kC1B), *dw2 = G(kC2W), *db2 = G(kC2B);
    if (t > 0) {  // thread 0 adds straight into grads, the others into their own
      dw1 = th.dw1.data(), db1 = th.db1.data(), dw2 = th.dw2.data(), db2 = th.db2.data();
      std::fill_n(dw1, s.k1 * kConv1Out, T(0)), std::fill_n(db1, kConv1Out, T(0));
      std::fill_n(dw2, s.k2 * kConv2Out, T(0)), std::fill_n(db2, kConv2Out, T(0));
    }
    pool_->Barrier();
    auto [n0, n1] = Split(N, t, nt);
    for (int n = n0; n < n1; ++n) {
      if (!ws.mask[n]) continue;  // padding: no gradient reaches the encoder
      T* dz2 = &ws.da2[size_t(n) * s.flat];
      ActBackward<T>(act, s.flat, &ws.a2[size_t(n) * s.flat],
                     sw ? &ws.z2[size_t(n) * s.flat] : nullptr, dz2);
      T* da1 = th.da1.data();
      std::fill_n(da1, A1, T(0));
      const bool direct = DirectConv<T>();
      if constexpr (std::is_same_v<T, float>) {
        if (direct) Conv2BackwardWeightsDirect(&ws.a1[n * A1], s.p1, s.p2, dz2, dw2, db2);
      }
      for (int y0 = 0; y0 < s.p2; y0 += r2) {
        const int y1 = std::min(s.p2, y0 + r2), rows = (y1 - y0) * s.p2;
        const T* dz = dz2 + size_t(y0) * s.p2 * kConv2Out;
        if (direct) {  // only the input gradient is left: dcol = dz w^T
          MapR<T>(th.dcol.data(), rows, s.k2).noalias() =
              CMapR<T>(dz, rows, kConv2Out) * CMapR<T>(P(kC2W), s.k2, kConv2Out).transpose();
        } else {
          Im2Col<T, T>(g2, &ws.a1[n * A1], T(1), y0, y1, th.col.data());
          ConvBackward<T>(rows, s.k2, kConv2Out, th.col.data(), P(kC2W), dz, dw2, db2,
                          th.dcol.data());
        }
        Col2ImAdd<T>(g2, th.dcol.data(), y0, y1, da1);
      }
      ActBackward<T>(act, A1, &ws.a1[n * A1], sw ? &ws.z1[n * A1] : nullptr, da1);
      if constexpr (std::is_same_v<T, float>) {
        if (DirectConv<T>()) {  // conv1: weights only, the image needs no gradient
          PixelsToFloat(ws.obs + n * A0, s.s0, 0, s.s0, th.img.data());
          Conv1BackwardWeightsDirect(th.img.data(), s.s0, s.p1, da1, 0, s.p1, dw1, db1);
          continue;
        }
      }
      for (int y0 = 0; y0 < s.p1; y0 += r1) {  // conv1: weights only, the image needs none
        const int y1 = std::min(s.p1, y0 + r1);
        Im2Col<uint8_t, T>(g1, ws.obs + n * A0, T(1) / T(255), y0, y1, th.col.data());
        ConvBackward<T>((y1 - y0) * s.p1, s.k1, kConv1Out, th.col.data(), P(kC1W),
                        da1 + size_t(y0) * s.p1 * kConv1Out, dw1, db1, nullptr);
      }
    }
  });
  for (int t = 1; t < nt; ++t) {
    auto add = [](T* dst, const std::vector<T>& src, size_t n) {
      for (size_t i = 0; i < n; ++i) dst[i] += src[i];
    };
    add(G(kC1W), ws.th[t].dw1, size_t(s.k1) * kConv1Out), add(G(kC1B), ws.th[t].db1, kConv1Out);
    add(G(kC2W), ws.th[t].dw2, size_t(s.k2) * kConv2Out), add(G(kC2B), ws.th[t].db2, kConv2Out);
  }
}

template class NetT<float>;
template class NetT<double>;

}  // namespace colonsim::nn
