// Adam with bias correction and global gradient-norm clipping, over the net's
// flat parameter and gradient buffers.
#ifndef COLONSIM_NN_OPTIM_H_
#define COLONSIM_NN_OPTIM_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "colonsim/nn/buffer.h"

namespace colonsim {
class ThreadPool;
}  // namespace colonsim

namespace colonsim::nn {

// --------------------------------- Adam -------------------------------------
struct AdamConfig {
  float beta1 = 0.9f;   // PyTorch / ML-Agents default
  float beta2 = 0.999f; // PyTorch / ML-Agents default
  float eps = 1e-8f;    // PyTorch default
  bool operator==(const AdamConfig&) const = default;
};

class Adam {
 public:
  // moments for a buffer of n floats, zeroed
  explicit Adam(size_t n, AdamConfig config = {});

  // p -= lr * mhat / (sqrt(vhat) + eps) with mhat, vhat bias-corrected by the
  // step count, for g = grads * grad_scale (pass the clipping factor here to
  // save a pass); with zero_grads the grads are cleared as they are read (saves
  // the next ZeroGrads). Shared out over the threads of `pool` (nullptr: the
  // calling thread alone) in claimed chunks; each element's update is the
  // same whichever thread takes it.
  void Step(float* params, float* grads, float lr, ThreadPool* pool = nullptr, float grad_scale = 1.0f,
            bool zero_grads = false);

  size_t size() const { return m_.size(); }
  int64_t step() const { return step_; }
  const AdamConfig& config() const { return config_; }
  // the moments and step, for checkpoints
  float* m() { return m_.data(); }
  float* v() { return v_.data(); }
  const float* m() const { return m_.data(); }
  const float* v() const { return v_.data(); }
  void set_step(int64_t s) { step_ = s; }

 private:
  AdamConfig config_;
  Buffer<float> m_, v_;
  int64_t step_ = 0;
};

// ------------------------------- clipping -----------------------------------
// the global L2 norm of n gradients
float GradNorm(const float* grads, size_t n);
// the factor that brings a gradient of norm `norm` to at most max_norm (as
// torch.nn.utils.clip_grad_norm_): 1, or max_norm / (norm + 1e-6)
float ClipScale(float norm, float max_norm);
// scales grads so their global L2 norm is at most max_norm; returns the norm
// before scaling (what a trainer logs)
float ClipGradNorm(float* grads, size_t n, float max_norm);

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_OPTIM_H_
