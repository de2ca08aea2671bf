#include "colonsim/nn/optim.h"

#include <algorithm>
#include <cmath>

#include "colonsim/common/thread_pool.h"

namespace colonsim::nn {

Adam::Adam(size_t n, AdamConfig config) : config_(config), m_(n, 0.0f), v_(n, 0.0f) {}

void Adam::Step(float* params, float* grads, float lr, ThreadPool* pool, float grad_scale,
                bool zero_grads) {
  ++step_;
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.eps;
  // bias corrections folded into the step size and the v scale
  const double c1 = 1.0 - std::pow(double(b1), double(step_));
  const double c2 = 1.0 - std::pow(double(b2), double(step_));
  const float step = float(lr / c1), vscale = float(1.0 / c2);
  float* m = m_.data();
  float* v = v_.data();
  const size_t n = m_.size();
  auto range = [&](size_t lo, size_t hi) {
#pragma omp simd
    for (size_t i = lo; i < hi; ++i) {
      const float g = grads[i] * grad_scale;
      m[i] = b1 * m[i] + (1.0f - b1) * g;
      v[i] = b2 * v[i] + (1.0f - b2) * g * g;
      params[i] -= step * m[i] / (std::sqrt(v[i] * vscale) + eps);
      if (zero_grads) grads[i] = 0.0f;
    }
  };
  if (!pool || pool->size() <= 1) {
    range(0, n);
    return;
  }
  // chunks are claimed, not assigned by thread: a worker that wakes late
  // leaves its share to the caller instead of leaving it unstepped
  const size_t chunk = (n / (4 * pool->size()) + 15) / 16 * 16 + 16;  // 64-byte aligned
  TaskCounter tasks;
  pool->Run([&](int) {
    for (size_t lo; (lo = tasks.Claim() * chunk) < n;) range(lo, std::min(n, lo + chunk));
  });
}

float GradNorm(const float* grads, size_t n) {
  double sq = 0;
#pragma omp simd reduction(+ : sq)
  for (size_t i = 0; i < n; ++i) sq += double(grads[i]) * grads[i];
  return float(std::sqrt(sq));
}

float ClipScale(float norm, float max_norm) {
  return norm > max_norm ? max_norm / (norm + 1e-6f) : 1.0f;
}

float ClipGradNorm(float* grads, size_t n, float max_norm) {
  const float norm = GradNorm(grads, n), s = ClipScale(norm, max_norm);
  if (s != 1.0f)
    for (size_t i = 0; i < n; ++i) grads[i] *= s;
  return norm;
}

}  // namespace colonsim::nn
