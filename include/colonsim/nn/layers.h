// The network's layers as free functions, forward and backward side by side
// (llm.c style). Each works on one block of rows (a sample or part of one) so
// the net can split a batch across threads; the net composes them. Matrices
// are row-major; T is float (product) or double (gradient checks).
#ifndef COLONSIM_NN_LAYERS_H_
#define COLONSIM_NN_LAYERS_H_

#include <Eigen/Core>
#include <cstdint>

#include "colonsim/nn/net_config.h"

namespace colonsim::nn {

template <typename T>
using MatR = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using MapR = Eigen::Map<MatR<T>>;
template <typename T>
using CMapR = Eigen::Map<const MatR<T>>;
// rows `stride` elements apart (a time step inside a batch of sequences)
template <typename T>
using MapRS = Eigen::Map<MatR<T>, 0, Eigen::OuterStride<>>;
template <typename T>
using CMapRS = Eigen::Map<const MatR<T>, 0, Eigen::OuterStride<>>;

// ------------------------------- activations --------------------------------
// x: [rows, cols]. In place: x <- act(x + bias[j]); bias nullable; z (nullable, only
// swish needs it) keeps the pre-activation for the backward.
template <typename T>
void BiasActForward(Activation act, int rows, int cols, const T* bias, T* x, T* z);
// d: [n] gradient w.r.t. the output, becomes the gradient w.r.t. the
// pre-activation; relu and elu read the output a, swish reads z.
template <typename T>
void ActBackward(Activation act, int n, const T* a, const T* z, T* d);

// --------------------------------- im2col -----------------------------------
// Shapes: in [side, side, ch] HWC; out rows y0..y1 of the [p, p] output grid;
// col [(y1 - y0) * p, k * k * ch], patch order (ky, kx, c); col = in * scale
// when In is uint8 (pixels), col = in for float input (scale ignored).
struct ConvGeom {
  int side = 0, ch = 0, k = 0, stride = 0, p = 0;
  int patch() const { return k * k * ch; }
};
template <typename In, typename T>
void Im2Col(const ConvGeom& g, const In* in, T scale, int y0, int y1, T* col);
// the adjoint of Im2Col for output rows y0..y1: din [side, side, ch] += col2im(dcol)
template <typename T>
void Col2ImAdd(const ConvGeom& g, const T* dcol, int y0, int y1, T* din);

// ---------------------------------- conv ------------------------------------
// Shapes: col [rows, K] (from Im2Col), w [K, cout], b [cout], out [rows, cout].
// out = act(col w + b); the caller keeps col only as long as the block lives.
template <typename T>
void ConvForward(Activation act, int rows, int K, int cout, const T* col, const T* w,
                 const T* b, T* out, T* z);
// dout [rows, cout] is already dLoss/dpre-activation. dw += col^T dout,
// db += colsum(dout), dcol = dout w^T (nullable: the first layer needs none).
template <typename T>
void ConvBackward(int rows, int K, int cout, const T* col, const T* w, const T* dout,
                  T* dw, T* db, T* dcol);

// --------------------------------- linear -----------------------------------
// Shapes: x [n, in], w [in, out], b [out], y and z [n, out]; only columns
// c0..c1 are computed (a thread's share): y = act(x w + b), z as BiasActForward.
template <typename T>
void LinearForward(Activation act, int n, int in, int out, int c0, int c1, const T* x,
                   const T* w, const T* b, T* y, T* z);
// dy [n, out]. Over input rows k0..k1: dw[k0:k1] += x[:, k0:k1]^T dy,
// dx[:, k0:k1] = dy w[k0:k1]^T (dx nullable).
template <typename T>
void LinearBackward(int n, int in, int out, int k0, int k1, const T* x, const T* w,
                    const T* dy, T* dw, T* dx);

// ---------------------------------- LSTM ------------------------------------
// One step for `rows` sequences, PyTorch gate order (i, f, g, o).
// Shapes: gates [rows, 4H] pre-activations in, activated out; c_prev, c, h [rows, H].
// c = f*c_prev + i*g, h = o*tanh(c).
template <typename T>
void LstmCellForward(int rows, int H, T* gates, const T* c_prev, T* c, T* h);
// dh [rows, H] (total dLoss/dh), dc [rows, H] in: dLoss/dc from later steps,
// out: dLoss/dc_prev; dgates [rows, 4H] out: dLoss/dpre-activation.
template <typename T>
void LstmCellBackward(int rows, int H, const T* gates, const T* c_prev, const T* c,
                      const T* dh, T* dc, T* dgates);

}  // namespace colonsim::nn

#endif  // COLONSIM_NN_LAYERS_H_
