// Internal to src/nn (the net's two source files share it): tensor ids,
// helpers and the buffers the forward caches for the backward.
#ifndef COLONSIM_NN_NET_WORKSPACE_H_
#define COLONSIM_NN_NET_WORKSPACE_H_

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "colonsim/common/thread_pool.h"
#include "colonsim/nn/buffer.h"
#include "colonsim/nn/net.h"
#include "kernels.h"

namespace colonsim::nn {

namespace internal {

// tensor ids, in ParamLayout order
enum : int { kC1W, kC1B, kC2W, kC2B, kFcW, kFcB, kLW, kLB, kPiW, kPiB, kVW, kVB };

// conv work is cut into blocks of about this many output positions, so one
// block's im2col (and Eigen's packing of it) stays in L2 and on the stack
constexpr int kBlockPositions = 128;

template <typename V>
void Grow(V& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// float nets on AVX-512 run the convs with the direct kernels (nn/kernels.h)
template <typename T>
bool DirectConv() {
  return std::is_same_v<T, float> && HaveDirectConvKernels();
}

}  // namespace internal

// ------------------------------- workspace ----------------------------------
// Every buffer the forward caches and the backward uses, grown on demand and
// reused: steady-state steps allocate nothing.
template <typename T>
struct NetT<T>::Workspace {
  int B = 0, L = 0, N = 0;
  const uint8_t* obs = nullptr;
  std::vector<uint8_t> mask, start;        // [N]
  std::vector<int32_t> prev;               // [N, branches]
  Buffer<T> a1, z1;                   // [N, p1*p1*16] conv1 output (z: swish only)
  Buffer<T> a2, z2;                   // [N, flat] conv2 output
  Buffer<T> a3, z3;                   // [N, hidden] dense output
  Buffer<T> gates;                    // [N, 4H] activated gates
  Buffer<T> hp, cp, hs, cs;           // [N, H] state before / after each step
  Buffer<T> h0, c0;                   // [B, H]
  Buffer<T> dl, dv, dhs, da3, da2, dgates;  // backward, shaped as above
  Buffer<T> dh_next, dc_next, dhp;    // [B, H]
  struct Thread {
    Buffer<T> col, dcol, da1;
    Buffer<float> img;  // the sample's pixels as floats (direct conv1 kernels)
  };
  std::vector<Thread> th;
  // conv weight gradients of a fixed group of samples, summed in group order:
  // the sum is the same whichever thread ran a group, so training is bitwise
  // reproducible (a resumed run gives the uninterrupted run's curve)
  struct GradGroup {
    Buffer<T> dw1, db1, dw2, db2;
  };
  static constexpr int kGradGroups = 8;
  std::vector<GradGroup> groups;
  TaskCounter tasks[4];  // one per parallel phase of a Run
  void ResetTasks() {
    for (auto& c : tasks) c.Reset();
  }

  void Reserve(const NetShape& s, bool swish, int n, int b, int nt, bool train) {
    const size_t A1 = size_t(s.p1) * s.p1 * kConv1Out, H = s.lstm;
    internal::Grow(mask, n), internal::Grow(start, n), internal::Grow(prev, size_t(n) * s.num_branches);
    internal::Grow(a1, n * A1), internal::Grow(a2, size_t(n) * s.flat), internal::Grow(a3, size_t(n) * s.hidden);
    if (swish) internal::Grow(z1, n * A1), internal::Grow(z2, size_t(n) * s.flat), internal::Grow(z3, size_t(n) * s.hidden);
    internal::Grow(gates, n * 4 * H), internal::Grow(hp, n * H), internal::Grow(cp, n * H), internal::Grow(hs, n * H), internal::Grow(cs, n * H);
    internal::Grow(h0, b * H), internal::Grow(c0, b * H);
    if (th.size() < size_t(nt)) th.resize(nt);
    const size_t col = std::max<size_t>(size_t(internal::kBlockPositions + s.p1) * s.k1,
                                        size_t(internal::kBlockPositions + s.p2) * s.k2);
    for (auto& t : th) internal::Grow(t.col, col), internal::Grow(t.img, size_t(s.s0) * s.s0 * kInChannels);
    if (!train) return;
    internal::Grow(dl, size_t(n) * s.act_dim), internal::Grow(dv, n), internal::Grow(dhs, n * H);
    internal::Grow(da3, size_t(n) * s.hidden), internal::Grow(da2, size_t(n) * s.flat), internal::Grow(dgates, n * 4 * H);
    internal::Grow(dh_next, b * H), internal::Grow(dc_next, b * H), internal::Grow(dhp, b * H);
    for (auto& t : th) internal::Grow(t.dcol, col), internal::Grow(t.da1, A1);
    if (groups.size() < size_t(kGradGroups)) groups.resize(kGradGroups);
    for (auto& g : groups) {
      internal::Grow(g.dw1, size_t(s.k1) * kConv1Out), internal::Grow(g.db1, kConv1Out);
      internal::Grow(g.dw2, size_t(s.k2) * kConv2Out), internal::Grow(g.db2, kConv2Out);
    }
  }
};

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_NET_WORKSPACE_H_
