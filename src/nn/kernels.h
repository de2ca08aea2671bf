// Hand-written AVX-512 kernels for the two convolutions. With 16 or 32
// output channels, im2col + GEMM spends as much on copying and packing the
// patches as on arithmetic; these read the input maps in place, keep one
// block of outputs (or of weight gradients) in registers and broadcast the
// inputs. Float only; the double net (gradient checks) and non-AVX-512 builds
// use the im2col path in layers.h, and the tests compare the two.
#ifndef COLONSIM_NN_KERNELS_H_
#define COLONSIM_NN_KERNELS_H_

#include <cstdint>

namespace colonsim::nn {

// true when built with AVX-512 (the kernels below exist)
bool HaveDirectConvKernels();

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

// Conv2 (16 -> 32 channels, 4x4, stride 2). Shapes: a [p1, p1, 16] conv1
// output, w [4*4*16, 32], b [32], out [(y1 - y0) * p2, 32] = conv(a) + b.
void Conv2ForwardDirect(const float* a, int p1, int p2, const float* w, const float* b, int y0,
                        int y1, float* out);
// dz [p2 * p2, 32] (a whole sample): dw [4*4*16, 32] += patch^T dz, db += sum dz.
void Conv2BackwardWeightsDirect(const float* a, int p1, int p2, const float* dz, float* dw,
                                float* db);

// A dense product without packing, for inference-sized batches:
// y[:, c0:c1] (+)= x w[:, c0:c1], x [n, in] (row stride ldx), w [in, out],
// y [n, out] (row stride ldy); (c1 - c0) a multiple of 16. w is read in
// slabs of 256 rows that stay in L2 while every block of 6 rows passes.
// Eigen would pack all of w every call (as costly as the product for 1-8
// rows) and malloc its packing buffers (inference must not allocate).
void LinearNoPack(int n, int in, int out, int c0, int c1, const float* x, int ldx,
                  const float* w, float* y, int ldy, bool accumulate);

// Vectorised logistic and tanh for the LSTM gates (libm's scalar tanhf and
// expf were 10% of an inference step). exp is a degree-7 Taylor polynomial
// on [-ln2/2, ln2/2] times 2^n: relative error < 1e-7. In place allowed.
void SigmoidF(const float* x, float* y, int n);
void TanhF(const float* x, float* y, int n);

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_KERNELS_H_
