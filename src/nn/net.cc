#include "colonsim/nn/net.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <type_traits>

#include "colonsim/common/error.h"
#include "colonsim/common/thread_pool.h"
#include "kernels.h"
#include "colonsim/nn/layers.h"
#include "net_workspace.h"

namespace colonsim::nn {

using namespace internal;  // NOLINT: tensor ids and split helpers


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
NetT<T>::NetT(const NetConfig& config, ThreadPool& pool) : NetT(config, 1) {
  set_pool(&pool);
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
  own_pool_ = std::make_unique<ThreadPool>(n);
  pool_ = own_pool_.get();
}

template <typename T>
void NetT<T>::set_pool(ThreadPool* pool) {
  if (!pool) {
    set_num_threads(1);
    return;
  }
  own_pool_.reset();
  pool_ = pool;
}

template <typename T>
int NetT<T>::num_threads() const {
  return pool_->size();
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
                     pool_->size(), false);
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
  ws.Reserve(s, config_.activation == Activation::kSwish, N, ws.B, pool_->size(),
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
  // (convert: the float pixels of these rows are not in the thread's img yet)
  auto conv1 = [&](int t, int n, int y0, int y1, bool convert) {
    const size_t o = n * A1 + size_t(y0) * s.p1 * kConv1Out;
    if constexpr (std::is_same_v<T, float>) {
      if (DirectConv<T>()) {
        float* img = ws.th[t].img.data();
        if (convert)
          PixelsToFloat(ws.obs + n * A0, s.s0, y0 * kConv1Stride,
                        (y1 - 1) * kConv1Stride + kConv1K, img);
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
  // column chunks of the dense products: one per thread alone, else small
  // enough to be shared out dynamically
  const int fc_chunk = nt == 1 ? s.hidden : 32, gate_chunk = nt == 1 ? H4 : 128;
  ws.ResetTasks();
  pool_->Run([&](int t) {
    if (N >= nt) {  // whole samples: conv2 reads the conv1 rows this thread just wrote
      for (int n; (n = int(ws.tasks[0].Claim())) < N;) {
        if (DirectConv<T>()) PixelsToFloat(ws.obs + n * A0, s.s0, 0, s.s0, ws.th[t].img.data());
        for (int y0 = 0; y0 < s.p1; y0 += r1)
          conv1(t, n, y0, std::min(s.p1, y0 + r1), !DirectConv<T>());
        for (int y0 = 0; y0 < s.p2; y0 += r2) conv2(t, n, y0, std::min(s.p2, y0 + r2));
        ws.tasks[0].Finish();
      }
      ws.tasks[0].WaitAll(N);
    } else {  // fewer samples than threads: share rows, sync between the layers
      for (int task; (task = int(ws.tasks[0].Claim())) < N * nb1;) {
        const int n = task / nb1, y0 = (task % nb1) * r1;
        conv1(t, n, y0, std::min(s.p1, y0 + r1), true);
        ws.tasks[0].Finish();
      }
      ws.tasks[0].WaitAll(N * nb1);
      for (int task; (task = int(ws.tasks[1].Claim())) < N * nb2;) {
        const int n = task / nb2, y0 = (task % nb2) * r2;
        conv2(t, n, y0, std::min(s.p2, y0 + r2));
        ws.tasks[1].Finish();
      }
      ws.tasks[1].WaitAll(N * nb2);
    }
    for (int c0; (c0 = int(ws.tasks[2].Claim()) * fc_chunk) < s.hidden;) {
      LinearForward<T>(act, N, s.flat, s.hidden, c0, std::min(s.hidden, c0 + fc_chunk),
                       ws.a2.data(), P(kFcW), P(kFcB), ws.a3.data(), sw ? ws.z3.data() : nullptr);
      ws.tasks[2].Finish();
    }
    if (split_gates) {
      ws.tasks[2].WaitAll((s.hidden + fc_chunk - 1) / fc_chunk);
      for (int g0; (g0 = int(ws.tasks[3].Claim()) * gate_chunk) < H4;)
        LinearForward<T>(Activation::kIdentity, N, s.hidden, H4, g0, std::min(H4, g0 + gate_chunk),
                         ws.a3.data(), P(kLW), P(kLB), ws.gates.data(), nullptr);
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

template class NetT<float>;
template class NetT<double>;

}  // namespace colonsim::nn
