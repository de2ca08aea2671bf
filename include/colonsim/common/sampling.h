// Categorical distributions over a few logits: softmax, log-softmax and a
// sample by a uniform draw, all in double. The arithmetic is fixed (shift by
// the largest logit, exponentials summed in index order, the draw compared
// with the running sum) because training's bitwise reproducibility rests on
// it: the collector's samples and the loss's probabilities come from here.
#ifndef COLONSIM_COMMON_SAMPLING_H_
#define COLONSIM_COMMON_SAMPLING_H_

#include <span>

namespace colonsim {

// probs[j] = exp(z_j - max z) / sum_k exp(z_k - max z); probs.size() == logits.size()
void Softmax(std::span<const float> logits, std::span<double> probs);

// log_probs[j] = (z_j - max z) - log sum_k exp(z_k - max z)
void LogSoftmax(std::span<const float> logits, std::span<double> log_probs);

struct CategoricalSample {
  int index = 0;
  double log_prob = 0;  // as LogSoftmax gives it
};

// the category a uniform draw u in [0, 1) picks: the first j whose running
// sum of exp(z_k - max z), k <= j, exceeds u times their total (the last
// category takes what rounding leaves)
CategoricalSample SampleCategorical(std::span<const float> logits, double u);

}  // namespace colonsim

#endif  // COLONSIM_COMMON_SAMPLING_H_
