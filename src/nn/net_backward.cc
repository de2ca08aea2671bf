// The network's backward pass: heads, LSTM through time, dense, convs.
#include <algorithm>
#include <cstring>
#include <type_traits>

#include "colonsim/common/error.h"
#include "colonsim/common/thread_pool.h"
#include "kernels.h"
#include "colonsim/nn/layers.h"
#include "colonsim/nn/net.h"
#include "net_workspace.h"

namespace colonsim::nn {

using namespace internal;  // NOLINT: tensor ids and split helpers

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
  const int num_groups = std::min(N, Workspace::kGradGroups);
  const int k_chunk = nt == 1 ? s.flat : (s.flat / 4 + 15) / 16 * 16;  // dense rows per task
  ws.ResetTasks();
  pool_->Run([&](int t) {
    for (int k0; (k0 = int(ws.tasks[0].Claim()) * k_chunk) < s.flat;) {
      LinearBackward<T>(N, s.flat, s.hidden, k0, std::min(s.flat, k0 + k_chunk), ws.a2.data(),
                        P(kFcW), ws.da3.data(), G(kFcW), ws.da2.data());
      ws.tasks[0].Finish();
    }
    auto& th = ws.th[t];
    ws.tasks[0].WaitAll((s.flat + k_chunk - 1) / k_chunk);  // da2 complete
    for (int gi; (gi = int(ws.tasks[1].Claim())) < num_groups;) {
      auto& grp = ws.groups[gi];
      T *dw1 = grp.dw1.data(), *db1 = grp.db1.data(), *dw2 = grp.dw2.data(), *db2 = grp.db2.data();
      std::fill_n(dw1, s.k1 * kConv1Out, T(0)), std::fill_n(db1, kConv1Out, T(0));
      std::fill_n(dw2, s.k2 * kConv2Out, T(0)), std::fill_n(db2, kConv2Out, T(0));
      for (int n = gi * N / num_groups; n < (gi + 1) * N / num_groups; ++n) {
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
    }
  });
  for (int gi = 0; gi < num_groups; ++gi) {  // in group order, whoever ran them
    auto add = [](T* dst, const Buffer<T>& src, size_t n) {
      for (size_t i = 0; i < n; ++i) dst[i] += src[i];
    };
    const auto& grp = ws.groups[gi];
    add(G(kC1W), grp.dw1, size_t(s.k1) * kConv1Out), add(G(kC1B), grp.db1, kConv1Out);
    add(G(kC2W), grp.dw2, size_t(s.k2) * kConv2Out), add(G(kC2B), grp.db2, kConv2Out);
  }
}

template void NetT<float>::TrainBackward(const float*, const float*);
template void NetT<double>::TrainBackward(const double*, const double*);

}  // namespace colonsim::nn
