// Hand-written AVX-512 kernels for the first convolution (3 -> 16 channels,
// 8x8, stride 4), the layer where im2col + GEMM loses most: with only 16
// output channels, copying and packing the patches costs as much as the
// arithmetic. These read the (float) image directly instead. Float only; the
// double net and non-AVX-512 builds use the im2col path in layers.h.
#ifndef COLONSIM_NN_KERNELS_H_
#define COLONSIM_NN_KERNELS_H_

#include <cstdint>

namespace colonsim::nn {

// true when built with AVX-512 (the kernels below exist)
bool HaveConv1Kernels();

// img [side, side, 3] uint8 -> f [side, side, 3] float in [0, 1], only the
// input rows r0..r1 (what output rows need)
void PixelsToFloat(const uint8_t* img, int side, int r0, int r1, float* f);

// Shapes: f [side, side, 3] float image, w [8*8*3, 16] (patch order ky,kx,c),
// b [16], out [(y1 - y0) * p, 16]: out = conv(f) + b for output rows y0..y1.
void Conv1ForwardDirect(const float* f, int side, int p, const float* w, const float* b,
                        int y0, int y1, float* out);
// dz [(y1 - y0) * p, 16] = dLoss/dpre-activation of those rows:
// dw [8*8*3, 16] += sum over positions of patch^T dz, db [16] += sum dz.
void Conv1BackwardWeightsDirect(const float* f, int side, int p, const float* dz, int y0,
                                int y1, float* dw, float* db);

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_KERNELS_H_
