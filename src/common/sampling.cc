#include "colonsim/common/sampling.h"

#include <algorithm>
#include <cmath>

namespace colonsim {
namespace {

// the largest logit, as a double
double MaxLogit(std::span<const float> z) { return *std::max_element(z.begin(), z.end()); }

// sum_k exp(z_k - m), in index order
double SumExp(std::span<const float> z, double m) {
  double sum = 0;
  for (const float v : z) sum += std::exp(v - m);
  return sum;
}

}  // namespace

void Softmax(std::span<const float> logits, std::span<double> probs) {
  const double m = MaxLogit(logits);
  double sum = 0;
  for (size_t j = 0; j < logits.size(); ++j) sum += probs[j] = std::exp(logits[j] - m);
  for (double& p : probs) p /= sum;
}

void LogSoftmax(std::span<const float> logits, std::span<double> log_probs) {
  const double m = MaxLogit(logits);
  const double log_sum = std::log(SumExp(logits, m));
  for (size_t j = 0; j < logits.size(); ++j) log_probs[j] = (logits[j] - m) - log_sum;
}

CategoricalSample SampleCategorical(std::span<const float> logits, double u) {
  const double m = MaxLogit(logits);
  const double sum = SumExp(logits, m);
  const double r = u * sum;
  const int last = static_cast<int>(logits.size()) - 1;
  // the exponentials again rather than a buffer: exp is deterministic, so the
  // running sum sees the very values SumExp added
  int k = 0;
  for (double acc = std::exp(logits[0] - m); k < last && r >= acc; acc += std::exp(logits[++k] - m)) {
  }
  return {k, (logits[k] - m) - std::log(sum)};
}

}  // namespace colonsim
