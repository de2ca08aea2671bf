// The learner's actor-critic: conv(16, 8x8/4) -> conv(32, 4x4/2) -> dense ->
// LSTM -> (logits per action branch, value). Hand-written forward and
// backward, all parameters in one flat buffer, gradients in a matching one.
// T is float for the product and double for the gradient checks.
//
// A training step, as bench_nn times it:
//   net.TrainForward(batch, logits, value);          // caches for the backward
//   /* loss -> dlogits, dvalue */
//   net.TrainBackward(dlogits, dvalue);              // grads() += dLoss/dparams
//   float norm = GradNorm(net.grads(), net.buffer_size());
//   adam.Step(net.params(), net.grads(), lr, net.pool(),
//             ClipScale(norm, max_norm), /*zero_grads=*/true);  // clip + step + clear
#ifndef COLONSIM_NN_NET_H_
#define COLONSIM_NN_NET_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "colonsim/nn/buffer.h"
#include "colonsim/nn/net_config.h"

namespace colonsim {
class ThreadPool;
}  // namespace colonsim

namespace colonsim::nn {

// -------------------------------- parameters --------------------------------
// One named tensor inside the flat buffer: [rows, cols] row-major at offset.
struct TensorInfo {
  std::string name;
  size_t offset = 0;
  int rows = 0, cols = 0;
  size_t size() const { return static_cast<size_t>(rows) * cols; }
};

// The tensors in buffer order (each offset 64-byte aligned; the gaps stay 0):
// conv1_w [8*8*3, 16] (patch order ky,kx,c), conv1_b, conv2_w [4*4*16, 32],
// conv2_b, fc_w [p2*p2*32 (HWC order), hidden], fc_b, lstm_w [hidden + prev +
// lstm, 4*lstm] (rows: dense input, previous actions, recurrent; columns:
// gates i,f,g,o), lstm_b [4*lstm], pi_w [lstm, act_dim], pi_b, v_w [lstm, 1], v_b.
std::vector<TensorInfo> ParamLayout(const NetConfig& c);

// -------------------------------- batches -----------------------------------
// B sequences of L steps; sample s = b * L + t. Pointers are borrowed; for
// training `obs` must stay alive until TrainBackward.
struct SeqBatch {
  int num_seqs = 0;                        // B
  int seq_len = 1;                         // L (1 for inference)
  const uint8_t* obs = nullptr;            // [B*L, S, S, 3] RGB HWC, top row first
  const float* h0 = nullptr;               // [B, lstm] state before step 0; nullptr: zeros
  const float* c0 = nullptr;               // [B, lstm]
  const int32_t* prev_actions = nullptr;   // [B*L, branches], -1 none; iff use_prev_action
  const uint8_t* mask = nullptr;           // [B*L] 1 real step, 0 padding; nullptr: all real
  const uint8_t* episode_start = nullptr;  // [B*L] 1: state reset to zero before this step
};
// Padding steps hold the LSTM state unchanged and get no gradient; an
// episode start zeroes the state before its step and stops the gradient there.

// ---------------------------------- net -------------------------------------
template <typename T>
class NetT {
 public:
  // throws Error when the config cannot make a network. The first runs on a
  // private pool of num_threads; the second on `pool`, shared and not owned
  // (it must outlive the net), as a training run shares its one pool.
  explicit NetT(const NetConfig& config, int num_threads = 1);
  NetT(const NetConfig& config, ThreadPool& pool);
  ~NetT();
  NetT(const NetT&) = delete;
  NetT& operator=(const NetT&) = delete;

  // He-style init for conv/dense, small policy head, forget-gate bias 1
  void InitParams(uint64_t seed);

  const NetConfig& config() const { return config_; }
  const NetShape& shape() const { return shape_; }
  const std::vector<TensorInfo>& layout() const { return layout_; }
  // the flat buffers (size buffer_size(), gaps between tensors included)
  T* params() { return params_.data(); }
  const T* params() const { return params_.data(); }
  T* grads() { return grads_.data(); }
  const T* grads() const { return grads_.data(); }
  size_t buffer_size() const { return params_.size(); }
  // true parameter count (947,130 at 128x128: one LSTM bias, PyTorch has two)
  size_t num_params() const;
  // a tensor by name; throws Error on an unknown name
  const TensorInfo& tensor(const std::string& name) const;

  // the threads inference and training split the batch over: a private pool
  // of 1..8, or a shared one (not owned; nullptr: a private one of 1). The
  // work is cut by the pool's size alone, so a shared pool gives the bits a
  // private one of the same size gives.
  void set_num_threads(int n);
  void set_pool(ThreadPool* pool);
  int num_threads() const;
  ThreadPool* pool() const { return pool_; }

  // --------------------------- inference ----------------------------------
  // pre-sizes the inference buffers so Infer never allocates for n <= max_n
  void ReserveInference(int max_n);
  // one step for N = in.num_seqs envs (seq_len 1). Outputs: logits [N, act_dim],
  // value [N], h_out/c_out [N, lstm] (may alias in.h0/in.c0).
  void Infer(const SeqBatch& in, T* logits, T* value, T* h_out, T* c_out);

  // ---------------------------- training ----------------------------------
  // forward over B*L samples, caching what the backward needs.
  // Outputs: logits [B*L, act_dim], value [B*L].
  void TrainForward(const SeqBatch& in, T* logits, T* value);
  // dlogits [B*L, act_dim], dvalue [B*L]: dLoss/d outputs of the last
  // TrainForward. Accumulates (+=) into grads(); padded steps are ignored.
  void TrainBackward(const T* dlogits, const T* dvalue);
  void ZeroGrads();

 private:
  struct Workspace;
  void Forward(const SeqBatch& in, Workspace& ws, T* logits, T* value);
  void Encode(Workspace& ws, int n);
  void Recur(Workspace& ws);
  void BackwardEncoder(Workspace& ws);
  const T* P(int id) const { return params_.data() + layout_[id].offset; }
  T* G(int id) { return grads_.data() + layout_[id].offset; }

  NetConfig config_;
  NetShape shape_;
  std::vector<TensorInfo> layout_;
  Buffer<T> params_, grads_;
  std::unique_ptr<ThreadPool> own_pool_;  // null while a shared pool is used
  ThreadPool* pool_ = nullptr;
  std::unique_ptr<Workspace> infer_ws_, train_ws_;
};

using Net = NetT<float>;

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_NET_H_
