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

bool HaveDirectConvKernels() { return true; }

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

// ----------------------------------- conv2 ----------------------------------

namespace {
constexpr int k2K = 4, k2C = 16, k2S = 2, k2Out = 32;
constexpr int k2Run = k2K * k2C;     // 64 contiguous floats per kernel row
constexpr int k2XStep = k2S * k2C;   // 32 floats between neighbouring patches

// R positions x 32 channels = 2R accumulators
template <int R>
inline void Conv2Block(const float* a, int width, const float* w, __m512 b0, __m512 b1, int y,
                       int x0, float* out) {
  __m512 lo[R], hi[R];
  for (int i = 0; i < R; ++i) lo[i] = b0, hi[i] = b1;
  for (int ky = 0; ky < k2K; ++ky) {
    const float* row = a + size_t(y * k2S + ky) * width + x0 * k2XStep;
    const float* wk = w + ky * k2Run * k2Out;
    for (int j = 0; j < k2Run; ++j) {
      const __m512 w0 = _mm512_loadu_ps(wk + j * k2Out), w1 = _mm512_loadu_ps(wk + j * k2Out + 16);
      for (int i = 0; i < R; ++i) {
        const __m512 v = _mm512_set1_ps(row[i * k2XStep + j]);
        lo[i] = _mm512_fmadd_ps(v, w0, lo[i]);
        hi[i] = _mm512_fmadd_ps(v, w1, hi[i]);
      }
    }
  }
  for (int i = 0; i < R; ++i) {
    _mm512_storeu_ps(out + i * k2Out, lo[i]);
    _mm512_storeu_ps(out + i * k2Out + 16, hi[i]);
  }
}
}  // namespace

void Conv2ForwardDirect(const float* a, int p1, int p2, const float* w, const float* b, int y0,
                        int y1, float* out) {
  const int width = p1 * k2C;
  const __m512 b0 = _mm512_loadu_ps(b), b1 = _mm512_loadu_ps(b + 16);
  for (int y = y0; y < y1; ++y) {
    float* o = out + size_t(y - y0) * p2 * k2Out;
    int x = 0;
    for (; x + 12 <= p2; x += 12) Conv2Block<12>(a, width, w, b0, b1, y, x, o + x * k2Out);
    for (; x + 4 <= p2; x += 4) Conv2Block<4>(a, width, w, b0, b1, y, x, o + x * k2Out);
    for (; x < p2; ++x) Conv2Block<1>(a, width, w, b0, b1, y, x, o + x * k2Out);
  }
}

void Conv2BackwardWeightsDirect(const float* a, int p1, int p2, const float* dz, float* dw,
                                float* db) {
  const int width = p1 * k2C;
  constexpr int kJ = 8;  // weight rows held in registers: 8 x 32 channels
  for (int ky = 0; ky < k2K; ++ky) {
    for (int j0 = 0; j0 < k2Run; j0 += kJ) {
      float* dwk = dw + (ky * k2Run + j0) * k2Out;
      __m512 lo[kJ], hi[kJ];
      for (int j = 0; j < kJ; ++j)
        lo[j] = _mm512_loadu_ps(dwk + j * k2Out), hi[j] = _mm512_loadu_ps(dwk + j * k2Out + 16);
      for (int y = 0; y < p2; ++y) {
        const float* row = a + size_t(y * k2S + ky) * width + j0;
        const float* d = dz + size_t(y) * p2 * k2Out;
        for (int x = 0; x < p2; ++x) {
          const __m512 d0 = _mm512_loadu_ps(d + x * k2Out), d1 = _mm512_loadu_ps(d + x * k2Out + 16);
          const float* px = row + x * k2XStep;
          for (int j = 0; j < kJ; ++j) {
            const __m512 v = _mm512_set1_ps(px[j]);
            lo[j] = _mm512_fmadd_ps(v, d0, lo[j]);
            hi[j] = _mm512_fmadd_ps(v, d1, hi[j]);
          }
        }
      }
      for (int j = 0; j < kJ; ++j) {
        _mm512_storeu_ps(dwk + j * k2Out, lo[j]);
        _mm512_storeu_ps(dwk + j * k2Out + 16, hi[j]);
      }
    }
  }
  __m512 s0 = _mm512_loadu_ps(db), s1 = _mm512_loadu_ps(db + 16);
  for (int r = 0; r < p2 * p2; ++r) {
    s0 = _mm512_add_ps(s0, _mm512_loadu_ps(dz + r * k2Out));
    s1 = _mm512_add_ps(s1, _mm512_loadu_ps(dz + r * k2Out + 16));
  }
  _mm512_storeu_ps(db, s0);
  _mm512_storeu_ps(db + 16, s1);
}

#else  // no AVX-512: the net uses im2col + GEMM instead

bool HaveDirectConvKernels() { return false; }
void Conv1ForwardDirect(const float*, int, int, const float*, const float*, int, int, float*) {}
void Conv1BackwardWeightsDirect(const float*, int, int, const float*, int, int, float*, float*) {}
void Conv2ForwardDirect(const float*, int, int, const float*, const float*, int, int, float*) {}
void Conv2BackwardWeightsDirect(const float*, int, int, const float*, float*, float*) {}

#endif

}  // namespace colonsim::nn
