#include "colonsim/nn/layers.h"

#include "kernels.h"

#include <cmath>
#include <cstring>
#include <type_traits>

namespace colonsim::nn {

// ------------------------------- activations --------------------------------

namespace {

template <typename T>
inline T Sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

// one element forward: returns act(v)
template <typename T>
inline T ActOne(Activation act, T v) {
  switch (act) {
    case Activation::kRelu: return v > T(0) ? v : T(0);
    case Activation::kElu: return v > T(0) ? v : std::expm1(v);
    case Activation::kSwish: return v * Sigmoid(v);
    case Activation::kIdentity: return v;
  }
  return v;
}

}  // namespace

template <typename T>
void BiasActForward(Activation act, int rows, int cols, const T* bias, T* x, T* z) {
  for (int r = 0; r < rows; ++r) {
    T* row = x + static_cast<size_t>(r) * cols;
    T* zrow = z ? z + static_cast<size_t>(r) * cols : nullptr;
    if (bias)
      for (int j = 0; j < cols; ++j) row[j] += bias[j];
    if (zrow) std::memcpy(zrow, row, sizeof(T) * cols);
    switch (act) {  // one loop per kind so each vectorises
      case Activation::kRelu:
        for (int j = 0; j < cols; ++j) row[j] = row[j] > T(0) ? row[j] : T(0);
        break;
      case Activation::kElu:
      case Activation::kSwish:
        for (int j = 0; j < cols; ++j) row[j] = ActOne(act, row[j]);
        break;
      case Activation::kIdentity: break;
    }
  }
}

template <typename T>
void ActBackward(Activation act, int n, const T* a, const T* z, T* d) {
  switch (act) {
    case Activation::kRelu:
      for (int i = 0; i < n; ++i) d[i] = a[i] > T(0) ? d[i] : T(0);
      break;
    case Activation::kElu:  // a' = 1 above zero, e^z = a + 1 below
      for (int i = 0; i < n; ++i) d[i] *= a[i] > T(0) ? T(1) : a[i] + T(1);
      break;
    case Activation::kSwish:  // a' = s (1 + z (1 - s))
      for (int i = 0; i < n; ++i) {
        T s = Sigmoid(z[i]);
        d[i] *= s * (T(1) + z[i] * (T(1) - s));
      }
      break;
    case Activation::kIdentity: break;
  }
}

// --------------------------------- im2col -----------------------------------

template <typename In, typename T>
void Im2Col(const ConvGeom& g, const In* in, T scale, int y0, int y1, T* col) {
  const int run = g.k * g.ch, patch = g.patch(), width = g.side * g.ch;
  // uint8 input: each input row is converted once (vectorised), then copied
  constexpr int kMaxRow = 4096;
  T row_buf[std::is_same_v<In, T> ? 1 : kMaxRow];
  for (int y = y0; y < y1; ++y) {
    for (int ky = 0; ky < g.k; ++ky) {
      const In* src = in + static_cast<size_t>(y * g.stride + ky) * width;
      const T* row;
      if constexpr (std::is_same_v<In, T>) {
        row = src;
      } else {
        for (int j = 0; j < width; ++j) row_buf[j] = static_cast<T>(src[j]) * scale;
        row = row_buf;
      }
      T* dst = col + static_cast<size_t>(y - y0) * g.p * patch + ky * run;
      for (int x = 0; x < g.p; ++x)
        std::memcpy(dst + static_cast<size_t>(x) * patch, row + x * g.stride * g.ch, sizeof(T) * run);
    }
  }
}

template <typename T>
void Col2ImAdd(const ConvGeom& g, const T* dcol, int y0, int y1, T* din) {
  const int run = g.k * g.ch;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < g.p; ++x) {
      for (int ky = 0; ky < g.k; ++ky) {
        T* dst = din + (static_cast<size_t>(y * g.stride + ky) * g.side + x * g.stride) * g.ch;
        for (int j = 0; j < run; ++j) dst[j] += dcol[j];
        dcol += run;
      }
    }
  }
}

// ---------------------------------- conv ------------------------------------

template <typename T>
void ConvForward(Activation act, int rows, int K, int cout, const T* col, const T* w,
                 const T* b, T* out, T* z) {
  MapR<T>(out, rows, cout).noalias() = CMapR<T>(col, rows, K) * CMapR<T>(w, K, cout);
  BiasActForward(act, rows, cout, b, out, z);
}

template <typename T>
void ConvBackward(int rows, int K, int cout, const T* col, const T* w, const T* dout,
                  T* dw, T* db, T* dcol) {
  CMapR<T> c(col, rows, K), d(dout, rows, cout);
  MapR<T>(dw, K, cout).noalias() += c.transpose() * d;
  Eigen::Map<Eigen::Matrix<T, 1, Eigen::Dynamic>>(db, cout) += d.colwise().sum();
  if (dcol) MapR<T>(dcol, rows, K).noalias() = d * CMapR<T>(w, K, cout).transpose();
}

// --------------------------------- linear -----------------------------------

template <typename T>
void LinearForward(Activation act, int n, int in, int out, int c0, int c1, const T* x,
                   const T* w, const T* b, T* y, T* z) {
  const int nc = c1 - c0;
  bool done = false;
  if constexpr (std::is_same_v<T, float>) {  // inference batches: stream w, no packing
    if (HaveDirectConvKernels() && n <= 64 && nc % 16 == 0) {
      LinearNoPack(n, in, out, c0, c1, x, in, w, y, out, false);
      done = true;
    }
  }
  if (!done) {
    MapRS<T> yb(y + c0, n, nc, Eigen::OuterStride<>(out));
    yb.noalias() = CMapR<T>(x, n, in) * CMapRS<T>(w + c0, in, nc, Eigen::OuterStride<>(out));
  }
  for (int r = 0; r < n; ++r)
    BiasActForward(act, 1, nc, b ? b + c0 : nullptr, y + static_cast<size_t>(r) * out + c0,
                   z ? z + static_cast<size_t>(r) * out + c0 : nullptr);
}

template <typename T>
void LinearBackward(int n, int in, int out, int k0, int k1, const T* x, const T* w,
                    const T* dy, T* dw, T* dx) {
  const int nk = k1 - k0;
  CMapR<T> d(dy, n, out);
  CMapRS<T> xb(x + k0, n, nk, Eigen::OuterStride<>(in));
  MapR<T>(dw + static_cast<size_t>(k0) * out, nk, out).noalias() += xb.transpose() * d;
  if (dx) {
    MapRS<T>(dx + k0, n, nk, Eigen::OuterStride<>(in)).noalias() =
        d * CMapR<T>(w + static_cast<size_t>(k0) * out, nk, out).transpose();
  }
}

// ---------------------------------- LSTM ------------------------------------

template <typename T>
void LstmCellForward(int rows, int H, T* gates, const T* c_prev, T* c, T* h) {
  if constexpr (std::is_same_v<T, float>) {  // vectorised gates, no libm calls
    if (HaveDirectConvKernels()) {
      for (int r = 0; r < rows; ++r) {
        float* gi = gates + size_t(r) * 4 * H;
        const float* cp = c_prev + size_t(r) * H;
        float* cr = c + size_t(r) * H;
        float* hr = h + size_t(r) * H;
        SigmoidF(gi, gi, 2 * H);            // i, f
        TanhF(gi + 2 * H, gi + 2 * H, H);   // g
        SigmoidF(gi + 3 * H, gi + 3 * H, H);  // o
        for (int j = 0; j < H; ++j) cr[j] = gi[H + j] * cp[j] + gi[j] * gi[2 * H + j];
        TanhF(cr, hr, H);
        for (int j = 0; j < H; ++j) hr[j] *= gi[3 * H + j];
      }
      return;
    }
  }
  for (int r = 0; r < rows; ++r) {
    T* gi = gates + static_cast<size_t>(r) * 4 * H;
    T* gf = gi + H;
    T* gg = gi + 2 * H;
    T* go = gi + 3 * H;
    const T* cp = c_prev + static_cast<size_t>(r) * H;
    T* cr = c + static_cast<size_t>(r) * H;
    T* hr = h + static_cast<size_t>(r) * H;
    for (int j = 0; j < H; ++j) {
      gi[j] = Sigmoid(gi[j]);
      gf[j] = Sigmoid(gf[j]);
      gg[j] = std::tanh(gg[j]);
      go[j] = Sigmoid(go[j]);
      cr[j] = gf[j] * cp[j] + gi[j] * gg[j];
      hr[j] = go[j] * std::tanh(cr[j]);
    }
  }
}

template <typename T>
void LstmCellBackward(int rows, int H, const T* gates, const T* c_prev, const T* c,
                      const T* dh, T* dc, T* dgates) {
  for (int r = 0; r < rows; ++r) {
    const T* gi = gates + static_cast<size_t>(r) * 4 * H;
    const T *gf = gi + H, *gg = gi + 2 * H, *go = gi + 3 * H;
    const T* cp = c_prev + static_cast<size_t>(r) * H;
    const T* cr = c + static_cast<size_t>(r) * H;
    const T* dhr = dh + static_cast<size_t>(r) * H;
    T* dcr = dc + static_cast<size_t>(r) * H;
    T* di = dgates + static_cast<size_t>(r) * 4 * H;
    T *df = di + H, *dg = di + 2 * H, *dO = di + 3 * H;
    if constexpr (std::is_same_v<T, float>) {
      if (HaveDirectConvKernels()) TanhF(cr, dO, H);  // tanh(c), parked in dO
    }
    for (int j = 0; j < H; ++j) {
      T tc;
      if constexpr (std::is_same_v<T, float>) {
        tc = HaveDirectConvKernels() ? dO[j] : std::tanh(cr[j]);
      } else {
        tc = std::tanh(cr[j]);
      }
      T dcj = dcr[j] + dhr[j] * go[j] * (T(1) - tc * tc);
      dO[j] = dhr[j] * tc * go[j] * (T(1) - go[j]);
      di[j] = dcj * gg[j] * gi[j] * (T(1) - gi[j]);
      dg[j] = dcj * gi[j] * (T(1) - gg[j] * gg[j]);
      df[j] = dcj * cp[j] * gf[j] * (T(1) - gf[j]);
      dcr[j] = dcj * gf[j];
    }
  }
}

// ----------------------------- instantiations -------------------------------

#define COLONSIM_NN_LAYERS(T)                                                              \
  template void BiasActForward<T>(Activation, int, int, const T*, T*, T*);                \
  template void ActBackward<T>(Activation, int, const T*, const T*, T*);                  \
  template void Im2Col<uint8_t, T>(const ConvGeom&, const uint8_t*, T, int, int, T*);     \
  template void Im2Col<T, T>(const ConvGeom&, const T*, T, int, int, T*);                 \
  template void Col2ImAdd<T>(const ConvGeom&, const T*, int, int, T*);                    \
  template void ConvForward<T>(Activation, int, int, int, const T*, const T*, const T*,   \
                               T*, T*);                                                   \
  template void ConvBackward<T>(int, int, int, const T*, const T*, const T*, T*, T*, T*); \
  template void LinearForward<T>(Activation, int, int, int, int, int, const T*, const T*, \
                                 const T*, T*, T*);                                       \
  template void LinearBackward<T>(int, int, int, int, int, const T*, const T*, const T*,  \
                                  T*, T*);                                                \
  template void LstmCellForward<T>(int, int, T*, const T*, T*, T*);                       \
  template void LstmCellBackward<T>(int, int, const T*, const T*, const T*, const T*, T*, \
                                    T*);
COLONSIM_NN_LAYERS(float)
COLONSIM_NN_LAYERS(double)
#undef COLONSIM_NN_LAYERS

}  // namespace colonsim::nn
