#include "colonsim/nn/optim.h"

#include <omp.h>

#include <cmath>

namespace colonsim::nn {

Adam::Adam(size_t n, AdamConfig config) : config_(config), m_(n, 0.0f), v_(n, 0.0f) {}

void Adam::Step(float* params, const float* grads, float lr, int num_threads) {
  ++step_;
  const float b1 = config_.beta1, b2 = config_.beta2, eps = config_.eps;
  // bias corrections folded into the step size and eps (the usual rewrite)
  const double c1 = 1.0 - std::pow(double(b1), double(step_));
  const double c2 = 1.0 - std::pow(double(b2), double(step_));
  const float step = float(lr / c1), vscale = float(1.0 / c2);
  float* m = m_.data();
  float* v = v_.data();
  const int64_t n = int64_t(m_.size());
#pragma omp parallel for simd num_threads(num_threads) schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    const float g = grads[i];
    m[i] = b1 * m[i] + (1.0f - b1) * g;
    v[i] = b2 * v[i] + (1.0f - b2) * g * g;
    params[i] -= step * m[i] / (std::sqrt(v[i] * vscale) + eps);
  }
}

float ClipGradNorm(float* grads, size_t n, float max_norm) {
  double sq = 0;
#pragma omp simd reduction(+ : sq)
  for (size_t i = 0; i < n; ++i) sq += double(grads[i]) * grads[i];
  const float norm = float(std::sqrt(sq));
  if (norm > max_norm && norm > 0) {
    const float s = max_norm / (norm + 1e-6f);  // as torch.nn.utils.clip_grad_norm_
    for (size_t i = 0; i < n; ++i) grads[i] *= s;
  }
  return norm;
}

}  // namespace colonsim::nn
