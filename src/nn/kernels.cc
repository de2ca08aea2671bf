#include "colonsim/nn/kernels.h"

#include <cstddef>

#ifdef __AVX512F__
#include <immintrin.h>
#endif

namespace colonsim::nn {

namespace {
constexpr int kK = 8, kC = 3, kS = 4, kOut = 16;
constexpr int kRun = kK * kC;  // one kernel row of a patch: 24 contiguous floats
constexpr int kXStep = kS * kC;  // floats between neighbouring patches in a row
}  // namespace

void PixelsToFloat(const uint8_t* img, int side, int r0, int r1, float* f) {
  const size_t a = size_t(r0) * side * kC, b = size_t(r1) * side * kC;
  const float s = 1.0f / 255.0f;
  for (size_t i = a; i < b; ++i) f[i] = float(img[i]) * s;
}

#ifdef __AVX512F__

bool HaveConv1Kernels() { return true; }

namespace {

// R neighbouring output positions of one row: R accumulators of 16 channels,
// each weight row loaded once and broadcast-multiplied by R pixels
template <int R>
inline void ForwardBlock(const float* f, int width, const float* w, __m512 bias, int y, int x0,
                         float* out) {
  __m512 acc[R];
  for (int i = 0; i < R; ++i) acc[i] = bias;
  for (int ky = 0; ky < kK; ++ky) {
    const float* row = f + size_t(y * kS + ky) * width + x0 * kXStep;
    const float* wk = w + ky * kRun * kOut;
    for (int j = 0; j < kRun; ++j) {
      const __m512 wv = _mm512_loadu_ps(wk + j * kOut);
      for (int i = 0; i < R; ++i)
        acc[i] = _mm512_fmadd_ps(_mm512_set1_ps(row[i * kXStep + j]), wv, acc[i]);
    }
  }
  for (int i = 0; i < R; ++i) _mm512_storeu_ps(out + i * kOut, acc[i]);
}

}  // namespace

void Conv1ForwardDirect(const float* f, int side, int p, const float* w, const float* b,
                        int y0, int y1, float* out) {
  const int width = side * kC;
  const __m512 bias = _mm512_loadu_ps(b);
  for (int y = y0; y < y1; ++y) {
    float* o = out + size_t(y - y0) * p * kOut;
    int x = 0;
    for (; x + 12 <= p; x += 12) ForwardBlock<12>(f, width, w, bias, y, x, o + x * kOut);
    for (; x + 4 <= p; x += 4) ForwardBlock<4>(f, width, w, bias, y, x, o + x * kOut);
    for (; x < p; ++x) ForwardBlock<1>(f, width, w, bias, y, x, o + x * kOut);
  }
}

void Conv1BackwardWeightsDirect(const float* f, int side, int p, const float* dz, int y0,
                                int y1, float* dw, float* db) {
  const int width = side * kC;
  // one kernel row (24 weights x 16 channels) lives in registers while every
  // position of the block streams past
  for (int ky = 0; ky < kK; ++ky) {
    __m512 acc[kRun];
    float* dwk = dw + ky * kRun * kOut;
    for (int j = 0; j < kRun; ++j) acc[j] = _mm512_loadu_ps(dwk + j * kOut);
    for (int y = y0; y < y1; ++y) {
      const float* row = f + size_t(y * kS + ky) * width;
      const float* d = dz + size_t(y - y0) * p * kOut;
      for (int x = 0; x < p; ++x) {
        const __m512 dv = _mm512_loadu_ps(d + x * kOut);
        const float* px = row + x * kXStep;
        for (int j = 0; j < kRun; ++j) acc[j] = _mm512_fmadd_ps(_mm512_set1_ps(px[j]), dv, acc[j]);
      }
    }
    for (int j = 0; j < kRun; ++j) _mm512_storeu_ps(dwk + j * kOut, acc[j]);
  }
  __m512 s = _mm512_loadu_ps(db);
  const int rows = (y1 - y0) * p;
  for (int r = 0; r < rows; ++r) s = _mm512_add_ps(s, _mm512_loadu_ps(dz + r * kOut));
  _mm512_storeu_ps(db, s);
}

#else  // no AVX-512: the net uses im2col + GEMM for conv1 instead

bool HaveConv1Kernels() { return false; }
void Conv1ForwardDirect(const float*, int, int, const float*, const float*, int, int, float*) {}
void Conv1BackwardWeightsDirect(const float*, int, int, const float*, int, int, float*, float*) {}

#endif

}  // namespace colonsim::nn
