#include "kernels.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>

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

// Cuts a row of p outputs into ceil(p / 12) blocks of near-equal width (31 ->
// 11 10 10): a narrow tail block would load a weight row per single FMA.
// f(std::integral_constant<int, R>, x0) runs one block of R.
template <typename F>
inline void ForEachBlock(int p, F&& f) {
  const int blocks = (p + 11) / 12;
  for (int b = 0, x = 0; b < blocks; ++b) {
    const int r = (p - x) / (blocks - b);  // the widest blocks come last
    switch (r) {
#define COLONSIM_NN_BLOCK(R) \
  case R: f(std::integral_constant<int, R>(), x); break;
      COLONSIM_NN_BLOCK(1) COLONSIM_NN_BLOCK(2) COLONSIM_NN_BLOCK(3) COLONSIM_NN_BLOCK(4)
      COLONSIM_NN_BLOCK(5) COLONSIM_NN_BLOCK(6) COLONSIM_NN_BLOCK(7) COLONSIM_NN_BLOCK(8)
      COLONSIM_NN_BLOCK(9) COLONSIM_NN_BLOCK(10) COLONSIM_NN_BLOCK(11) COLONSIM_NN_BLOCK(12)
#undef COLONSIM_NN_BLOCK
    }
    x += r;
  }
}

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
    ForEachBlock(p, [&](auto r, int x) {
      ForwardBlock<decltype(r)::value>(f, width, w, bias, y, x, o + x * kOut);
    });
  }
}

void Conv1BackwardWeightsDirect(const float* f, int side, int p, const float* dz, int y0,
                                int y1, float* dw, float* db) {
  const int width = side * kC;
  // Vectorised over the patch, not the channels: two kernel rows (48
  // contiguous weights of dw^T) x 8 channels = 24 accumulators, so each step
  // is 3 pixel loads + 8 broadcasts for 24 FMAs (channels-wide would need one
  // broadcast per FMA). dw^T is transposed into dw at the end.
  alignas(64) float dwt[kOut * kK * kRun];
  for (int ky = 0; ky < kK; ky += 2) {
    for (int c0 = 0; c0 < kOut; c0 += 8) {
      __m512 acc[8][3];
      for (int c = 0; c < 8; ++c)
        for (int v = 0; v < 3; ++v) acc[c][v] = _mm512_setzero_ps();
      for (int y = y0; y < y1; ++y) {
        const float* ra = f + size_t(y * kS + ky) * width;
        const float* rb = ra + width;  // the next kernel row
        const float* d = dz + size_t(y - y0) * p * kOut + c0;
        for (int x = 0; x < p; ++x) {
          const float* pa = ra + x * kXStep;
          const float* pb = rb + x * kXStep;
          const __m512 x0 = _mm512_loadu_ps(pa);
          const __m512 x1 = _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_loadu_ps(pa + 16)),
                                               _mm256_loadu_ps(pb), 1);
          const __m512 x2 = _mm512_loadu_ps(pb + 8);
          const float* dd = d + x * kOut;
          for (int c = 0; c < 8; ++c) {
            const __m512 g = _mm512_set1_ps(dd[c]);
            acc[c][0] = _mm512_fmadd_ps(g, x0, acc[c][0]);
            acc[c][1] = _mm512_fmadd_ps(g, x1, acc[c][1]);
            acc[c][2] = _mm512_fmadd_ps(g, x2, acc[c][2]);
          }
        }
      }
      for (int c = 0; c < 8; ++c)
        for (int v = 0; v < 3; ++v)
          _mm512_storeu_ps(dwt + (c0 + c) * kK * kRun + ky * kRun + v * 16, acc[c][v]);
    }
  }
  for (int k = 0; k < kK * kRun; ++k)
    for (int c = 0; c < kOut; ++c) dw[k * kOut + c] += dwt[c * kK * kRun + k];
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
    ForEachBlock(p2, [&](auto r, int x) {
      Conv2Block<decltype(r)::value>(a, width, w, b0, b1, y, x, o + x * k2Out);
    });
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

// --------------------------------- dense, no packing ------------------------

namespace {

// R rows x V*16 columns in registers over the k slab [k0, k1)
template <int R, int V>
inline void NoPackBlock(int k0, int k1, int out, const float* x, int ldx, const float* w,
                        float* y, int ldy, bool load) {
  __m512 acc[R][V];
  for (int i = 0; i < R; ++i)
    for (int v = 0; v < V; ++v)
      acc[i][v] = load ? _mm512_loadu_ps(y + size_t(i) * ldy + 16 * v) : _mm512_setzero_ps();
  for (int k = k0; k < k1; ++k) {
    const float* wk = w + size_t(k) * out;
    __m512 wv[V];
    for (int v = 0; v < V; ++v) wv[v] = _mm512_loadu_ps(wk + 16 * v);
    for (int i = 0; i < R; ++i) {
      const __m512 b = _mm512_set1_ps(x[size_t(i) * ldx + k]);
      for (int v = 0; v < V; ++v) acc[i][v] = _mm512_fmadd_ps(b, wv[v], acc[i][v]);
    }
  }
  for (int i = 0; i < R; ++i)
    for (int v = 0; v < V; ++v) _mm512_storeu_ps(y + size_t(i) * ldy + 16 * v, acc[i][v]);
}

// one row block across the columns c0..c1, at most 24 accumulators
template <int R>
inline void NoPackRows(int k0, int k1, int out, int c0, int c1, const float* x, int ldx,
                       const float* w, float* y, int ldy, bool load) {
  constexpr int kMaxV = 24 / R < 4 ? 24 / R : 4;
  for (int c = c0; c < c1;) {
    const int vecs = std::min(kMaxV, (c1 - c) / 16);
    switch (vecs) {
      case 1: NoPackBlock<R, 1>(k0, k1, out, x, ldx, w + c, y + c, ldy, load); break;
      case 2: NoPackBlock<R, 2>(k0, k1, out, x, ldx, w + c, y + c, ldy, load); break;
      case 3: NoPackBlock<R, kMaxV < 3 ? kMaxV : 3>(k0, k1, out, x, ldx, w + c, y + c, ldy, load); break;
      default: NoPackBlock<R, kMaxV>(k0, k1, out, x, ldx, w + c, y + c, ldy, load); break;
    }
    c += 16 * vecs;
  }
}

}  // namespace

void LinearNoPack(int n, int in, int out, int c0, int c1, const float* x, int ldx,
                  const float* w, float* y, int ldy, bool accumulate) {
  constexpr int kSlab = 256;
  for (int k0 = 0; k0 < in; k0 += kSlab) {
    const int k1 = std::min(in, k0 + kSlab);
    const bool load = accumulate || k0 > 0;
    for (int r = 0; r < n;) {
      // up to 8 rows stream w once; larger batches go 6 rows (4 vectors) a block
      const int rows = n - r <= 8 ? n - r : 6;
      const float* xr = x + size_t(r) * ldx;
      float* yr = y + size_t(r) * ldy;
      switch (rows) {
        case 1: NoPackRows<1>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        case 2: NoPackRows<2>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        case 3: NoPackRows<3>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        case 4: NoPackRows<4>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        case 5: NoPackRows<5>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        case 6: NoPackRows<6>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        case 7: NoPackRows<7>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
        default: NoPackRows<8>(k0, k1, out, c0, c1, xr, ldx, w, yr, ldy, load); break;
      }
      r += rows;
    }
  }
}

// -------------------------------- sigmoid, tanh -----------------------------

namespace {

// e^x for |x| <= 88: x = n ln2 + r, |r| <= ln2/2, e^r by Taylor to r^7
inline __m512 ExpV(__m512 x) {
  x = _mm512_min_ps(_mm512_max_ps(x, _mm512_set1_ps(-88.0f)), _mm512_set1_ps(88.0f));
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  // r = x - n ln2, ln2 split in two for precision
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693145751953125f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(1.428606765330187e-06f), r);
  __m512 p = _mm512_set1_ps(1.0f / 5040);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 720));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 120));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 24));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 6));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(0.5f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(p, n);
}

inline __m512 SigmoidV(__m512 x) {
  const __m512 one = _mm512_set1_ps(1.0f);
  return _mm512_div_ps(one, _mm512_add_ps(one, ExpV(_mm512_sub_ps(_mm512_setzero_ps(), x))));
}

template <typename F>
inline void Apply(const float* x, float* y, int n, F f) {
  int i = 0;
  for (; i + 16 <= n; i += 16) _mm512_storeu_ps(y + i, f(_mm512_loadu_ps(x + i)));
  if (i < n) {
    const __mmask16 m = __mmask16((1u << (n - i)) - 1);
    _mm512_mask_storeu_ps(y + i, m, f(_mm512_maskz_loadu_ps(m, x + i)));
  }
}

}  // namespace

void SigmoidF(const float* x, float* y, int n) { Apply(x, y, n, SigmoidV); }

void TanhF(const float* x, float* y, int n) {
  // tanh x = 2 sigmoid(2x) - 1 (absolute error ~1e-7 near 0, fine for gates)
  Apply(x, y, n, [](__m512 v) {
    const __m512 s = SigmoidV(_mm512_add_ps(v, v));
    return _mm512_sub_ps(_mm512_add_ps(s, s), _mm512_set1_ps(1.0f));
  });
}

#else  // no AVX-512: the net uses im2col + GEMM instead

bool HaveDirectConvKernels() { return false; }
void Conv1ForwardDirect(const float*, int, int, const float*, const float*, int, int, float*) {}
void Conv1BackwardWeightsDirect(const float*, int, int, const float*, int, int, float*, float*) {}
void Conv2ForwardDirect(const float*, int, int, const float*, const float*, int, int, float*) {}
void Conv2BackwardWeightsDirect(const float*, int, int, const float*, float*, float*) {}
void LinearNoPack(int, int, int, int, int, const float*, int, const float*, float*, int, bool) {}
void SigmoidF(const float* x, float* y, int n) {
  for (int i = 0; i < n; ++i) y[i] = 1.0f / (1.0f + std::exp(-x[i]));
}
void TanhF(const float* x, float* y, int n) {
  for (int i = 0; i < n; ++i) y[i] = std::tanh(x[i]);
}

#endif

}  // namespace colonsim::nn
