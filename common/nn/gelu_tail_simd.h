// GeluTailRows's, StrassenTailRows's, GeluLayerNormRows's and GeluLayerNormBackwardRows's vector
// paths (gelu_tail.h), written once over a vector type V (simd_avx512.h, simd_avx2.h,
// simd_portable.h) and instantiated in one file per kernel set (gelu_tail_avx512.cc,
// gelu_tail_avx2.cc, gelu_tail_portable.cc), each compiled for its ISA. Everything here is a
// template on V, so no two ISAs' code ever shares a symbol.
//
// gelu(x) = x / (1 + exp(-2u)), u = sqrt(2/pi) (x + 0.044715 x^3): the tanh form rewritten
// (0.5 (1 + tanh u) = sigmoid(2u)), which has no cancellation for negative x and costs one exp and
// one division. exp by Cody-Waite range reduction and Cephes's degree-5 polynomial for e^r on
// |r| <= ln2 / 2 (relative error about 1e-7), scaled by 2^m (V::Scale2: AVX-512's scalef, which
// saturates; elsewhere integer exponent bits, with the argument clamped to [-87, 88] first).
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>

#include "common/nn/gelu_tail.h"
#include "common/nn/strassen.h"

namespace dfc::nn::gelu_tail_internal::simd_tail {

// kLayerNormEps<float> (layer_norm.h), which is not included here: its Eigen code must not be
// compiled with an ISA's flags into a portable build.
template <class V>
inline constexpr float kEps = 1e-6f;

// count >= kLanes: a plain load; else the first `count` lanes, the others 0.
template <class V>
inline typename V::Reg LoadLanes(int count, const float* p) {
  return count >= V::kLanes ? V::LoadU(p) : V::LoadMasked(V::First(count), p);
}
template <class V>
inline void StoreLanes(int count, float* p, typename V::Reg v) {
  if (count >= V::kLanes) {
    V::StoreU(p, v);
  } else {
    V::StoreMasked(p, V::First(count), v);
  }
}

// LayerNorm's row statistics from the row's sums of h and h^2: E[h^2] - E[h]^2, clamped at 0.
template <class V>
inline void RowStats(typename V::Reg sum, typename V::Reg sq, int width, float* mean, float* rstd) {
  const float m = V::ReduceAdd(sum) / static_cast<float>(width);
  float var = V::ReduceAdd(sq) / static_cast<float>(width) - m * m;
  var = var > 0.0f ? var : 0.0f;
  *mean = m;
  *rstd = 1.0f / __builtin_sqrtf(var + kEps<V>);
}

// The helpers below work on U vectors at once, each step done for all U before the next: one
// vector's chain (~60 cycles of dependent latency through the exp and the division) leaves the FP
// scheduler too few independent operations to fill both FMA pipes, so the row loops interleave
// four vectors' chains in program order (the AVX-512 tail 20 % faster in isolation: 0.26 against
// 0.32 ns per value, 112 x 512 from L2). U = 1 serves the ragged last vector with the same
// operations, so every path gives the same bits.

// y = -2u = x (-2c - 2ck x^2), c = sqrt(2/pi), k = 0.044715; x2 = x^2 kept for gelu'.
template <class V, int U>
inline void GeluArgU(const typename V::Reg (&x)[U], typename V::Reg (&x2)[U],
                     typename V::Reg (&y)[U]) {
  constexpr float kC = 0.7978845608028654f;
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    x2[u] = V::Mul(x[u], x[u]);
    y[u] = V::Mul(x[u], V::Fmadd(V::Set1(-2.0f * kC * 0.044715f), x2[u], V::Set1(-2.0f * kC)));
  }
}

// den = 1 + exp(y). exp(y) is +inf (AVX-512) or ~1.7e38 for large y (x / den = -0 or nearly,
// gelu's limit for x -> -inf) and 0 for very negative y (x / 1 = x); NaN gives NaN.
template <class V, int U>
inline void OnePlusExpU(const typename V::Reg (&y_in)[U], typename V::Reg (&den)[U]) {
  typename V::Reg m[U], r[U], y[U];
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    y[u] = V::ClampExpArg(y_in[u]);
    m[u] = V::RoundNearest(V::Mul(y[u], V::Set1(1.44269504088896341f)));
  }
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    r[u] = V::Fnmadd(m[u], V::Set1(0.693359375f), y[u]);
    r[u] = V::Fnmadd(m[u], V::Set1(-2.12194440e-4f), r[u]);
    den[u] = V::Set1(1.9875691500e-4f);
  }
  for (const float c :
       {1.3981999507e-3f, 8.3334519073e-3f, 4.1665795894e-2f, 1.6666665459e-1f, 5.0000001201e-1f}) {
#pragma GCC unroll 4
    for (int u = 0; u < U; ++u) den[u] = V::Fmadd(den[u], r[u], V::Set1(c));
  }
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    den[u] = V::Fmadd(den[u], V::Mul(r[u], r[u]), V::Add(r[u], V::Set1(1.0f)));
    den[u] = V::Add(V::Set1(1.0f), V::Scale2(den[u], m[u]));
  }
}

// v <- gelu(v), in place.
template <class V, int U>
inline void GeluU(typename V::Reg (&v)[U]) {
  typename V::Reg x2[U], y[U], den[U];
  GeluArgU<V, U>(v, x2, y);
  OnePlusExpU<V, U>(y, den);
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) v[u] = V::Div(v[u], den[u]);
}

// U vectors of kLanes columns from j; `count` lanes of the last are in the row (only the ragged
// last vector, U = 1, has count < kLanes: lanes past it read as 0 and are not stored).
template <class V, int U, PreActivation kForm, bool kStats, bool kDot>
inline void Columns(int width, int j, int count, const float* a, const float* xi,
                    typename V::Reg m_prev, typename V::Reg r_prev, const GeluTailIn& in,
                    const GeluTailOut& out, float* g, std::uint16_t* g16, typename V::Reg& sum,
                    typename V::Reg& sq, typename V::Reg& dot) {
  constexpr int L = V::kLanes;
  typename V::Reg z[U];
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    const int c = j + L * u;
    z[u] = LoadLanes<V>(count, a + c);
    if constexpr (kForm == PreActivation::kFirst) {
      z[u] = V::Fmadd(V::Set1(in.t), LoadLanes<V>(count, in.wt + c), z[u]);
      for (int d = 0; d < in.x_dim; ++d) {
        z[u] = V::Fmadd(V::Set1(xi[d]),
                        LoadLanes<V>(count, in.wx + static_cast<std::size_t>(d) * width + c), z[u]);
      }
    } else if constexpr (kForm == PreActivation::kFolded) {
      const typename V::Reg c1 = LoadLanes<V>(count, in.c1 + c);
      const typename V::Reg c2 = LoadLanes<V>(count, in.c2 + c);
      z[u] = V::Fmadd(r_prev, V::Fnmadd(m_prev, c1, z[u]), c2);
    }
  }
  GeluU<V, U>(z);
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    const int c = j + L * u;
    // Lanes past the row: 0, so they add nothing to the sums.
    typename V::Reg h = count >= L ? z[u] : V::Keep(V::First(count), z[u]);
    if (g16 != nullptr) {
      h = V::RoundBf16(h);  // the statistics below then describe what the bf16 GEMM reads
      V::StoreBf16(g16 + c, count, h);
    } else {
      StoreLanes<V>(count, g + c, h);
    }
    if constexpr (kStats) {
      sum = V::Add(sum, h);
      sq = V::Fmadd(h, h, sq);
    }
    if constexpr (kDot) dot = V::Fmadd(h, LoadLanes<V>(count, out.w_dot + c), dot);
  }
}

template <class V, PreActivation kForm, bool kStats, bool kDot>
void RowsT(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  constexpr int L = V::kLanes;
  for (int i = 0; i < n; ++i) {
    const float* a = in.acc + static_cast<std::size_t>(i) * in.ld;
    float* g = out.g16 == nullptr ? out.g + static_cast<std::size_t>(i) * width : nullptr;
    std::uint16_t* g16 =
        out.g16 != nullptr ? out.g16 + static_cast<std::size_t>(i) * out.ld16 : nullptr;
    const float* xi =
        kForm == PreActivation::kFirst ? in.x + static_cast<std::size_t>(i) * in.x_dim : nullptr;
    const typename V::Reg m_prev = V::Set1(kForm == PreActivation::kFolded ? in.mean_prev[i] : 0);
    const typename V::Reg r_prev = V::Set1(kForm == PreActivation::kFolded ? in.rstd_prev[i] : 0);
    typename V::Reg sum = V::Zero(), sq = V::Zero(), dot = V::Zero();
    int j = 0;
    for (; j + 4 * L <= width; j += 4 * L) {
      Columns<V, 4, kForm, kStats, kDot>(width, j, L, a, xi, m_prev, r_prev, in, out, g, g16, sum,
                                         sq, dot);
    }
    for (; j + L <= width; j += L) {
      Columns<V, 1, kForm, kStats, kDot>(width, j, L, a, xi, m_prev, r_prev, in, out, g, g16, sum,
                                         sq, dot);
    }
    if (j < width) {
      Columns<V, 1, kForm, kStats, kDot>(width, j, width - j, a, xi, m_prev, r_prev, in, out, g,
                                         g16, sum, sq, dot);
    }
    if (g16 != nullptr) {
      for (int c = width; c < out.ld16; ++c) g16[c] = 0;  // the pad column the pairs read
    }
    if constexpr (kStats) RowStats<V>(sum, sq, width, out.mean + i, out.rstd + i);
    if constexpr (kDot) out.dot[i] = V::ReduceAdd(dot);
  }
}

template <class V, PreActivation kForm>
void RowsForm(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  const bool stats = out.mean != nullptr, dot = out.w_dot != nullptr;
  if (stats && dot) return RowsT<V, kForm, true, true>(n, width, in, out);
  if (stats) return RowsT<V, kForm, true, false>(n, width, in, out);
  if (dot) return RowsT<V, kForm, false, true>(n, width, in, out);
  RowsT<V, kForm, false, false>(n, width, in, out);
}

template <class V>
void Rows(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  switch (in.form) {
    case PreActivation::kFirst:
      return RowsForm<V, PreActivation::kFirst>(n, width, in, out);
    case PreActivation::kPlain:
      return RowsForm<V, PreActivation::kPlain>(n, width, in, out);
    case PreActivation::kFolded:
      return RowsForm<V, PreActivation::kFolded>(n, width, in, out);
  }
}

// StrassenTailRows (gelu_tail.h): one row pair (i, i + h) at a time; at each column step j < w2
// the four values (i, j), (i, j + w2), (i + h, j), (i + h, j + w2), i.e. C11, C12, C21, C22, go
// through GeluU<4> together and leave as the next layer's seven operands. w2 must be a multiple of
// kLanes.
template <class V, PreActivation kForm, bool kOperands, bool kDot>
void StrassenRowsT(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  using Reg = typename V::Reg;
  constexpr int L = V::kLanes;
  const GeluTailIn& r = in.rows;
  const int h = (n + 1) / 2, w2 = width / 2;
  for (int i = 0; i < h; ++i) {
    const int ib = i + h;
    const bool bottom = ib < n;
    const std::size_t o = static_cast<std::size_t>(i) * w2;
    Reg m_prev[2] = {V::Zero(), V::Zero()};
    Reg r_prev[2] = {V::Zero(), V::Zero()};
    const float* base[2] = {nullptr, nullptr};
    const float* xi[2] = {nullptr, nullptr};
    if constexpr (kForm == PreActivation::kFolded) {
      m_prev[0] = V::Set1(r.mean_prev[i]);
      r_prev[0] = V::Set1(r.rstd_prev[i]);
      if (bottom) {
        m_prev[1] = V::Set1(r.mean_prev[ib]);
        r_prev[1] = V::Set1(r.rstd_prev[ib]);
      }
    } else {
      base[0] = r.acc + static_cast<std::size_t>(i) * r.ld;
      xi[0] = r.x + static_cast<std::size_t>(i) * r.x_dim;
      base[1] = bottom ? r.acc + static_cast<std::size_t>(ib) * r.ld : nullptr;
      xi[1] = bottom ? r.x + static_cast<std::size_t>(ib) * r.x_dim : nullptr;
    }
    Reg sum[2] = {V::Zero(), V::Zero()};
    Reg sq[2] = {V::Zero(), V::Zero()};
    Reg dot[2] = {V::Zero(), V::Zero()};
    for (int j = 0; j < w2; j += L) {
      Reg z[4];  // C11, C12 (row i), C21, C22 (row i + h)
      if constexpr (kForm == PreActivation::kFolded) {
        Reg p[7];
#pragma GCC unroll 7
        for (int q = 0; q < 7; ++q) p[q] = V::LoadU(in.m[q] + o + j);
        z[0] = V::Add(V::Sub(V::Add(p[0], p[3]), p[4]), p[6]);
        z[1] = V::Add(p[2], p[4]);
        z[2] = V::Add(p[1], p[3]);
        z[3] = V::Add(V::Add(V::Sub(p[0], p[1]), p[2]), p[5]);
#pragma GCC unroll 4
        for (int u = 0; u < 4; ++u) {
          const int c = j + (u & 1) * w2;
          z[u] = V::Fmadd(r_prev[u >> 1], V::Fnmadd(m_prev[u >> 1], V::LoadU(r.c1 + c), z[u]),
                          V::LoadU(r.c2 + c));
        }
      } else {
#pragma GCC unroll 4
        for (int u = 0; u < 4; ++u) {
          const int c = j + (u & 1) * w2, row = u >> 1;
          if (base[row] == nullptr) {
            z[u] = V::Zero();
            continue;
          }
          z[u] = V::Fmadd(V::Set1(r.t), V::LoadU(r.wt + c), V::LoadU(base[row] + c));
          for (int d = 0; d < r.x_dim; ++d) {
            z[u] = V::Fmadd(V::Set1(xi[row][d]),
                            V::LoadU(r.wx + static_cast<std::size_t>(d) * width + c), z[u]);
          }
        }
      }
      GeluU<V, 4>(z);
      if (!bottom) z[2] = z[3] = V::Zero();
#pragma GCC unroll 4
      for (int u = 0; u < 4; ++u) {
        sum[u >> 1] = V::Add(sum[u >> 1], z[u]);
        sq[u >> 1] = V::Fmadd(z[u], z[u], sq[u >> 1]);
        if constexpr (kDot) {
          dot[u >> 1] = V::Fmadd(z[u], V::LoadU(out.w_dot + j + (u & 1) * w2), dot[u >> 1]);
        }
      }
      if constexpr (kOperands) {
        float* const* a = out.operands;
        V::StoreU(a[kA11] + o + j, z[0]);
        V::StoreU(a[kA22] + o + j, z[3]);
        V::StoreU(a[kA11PlusA22] + o + j, V::Add(z[0], z[3]));
        V::StoreU(a[kA21PlusA22] + o + j, V::Add(z[2], z[3]));
        V::StoreU(a[kA11PlusA12] + o + j, V::Add(z[0], z[1]));
        V::StoreU(a[kA21MinusA11] + o + j, V::Sub(z[2], z[0]));
        V::StoreU(a[kA12MinusA22] + o + j, V::Sub(z[1], z[3]));
      }
    }
    RowStats<V>(sum[0], sq[0], width, out.mean + i, out.rstd + i);
    if constexpr (kDot) out.dot[i] = V::ReduceAdd(dot[0]);
    if (bottom) {
      RowStats<V>(sum[1], sq[1], width, out.mean + ib, out.rstd + ib);
      if constexpr (kDot) out.dot[ib] = V::ReduceAdd(dot[1]);
    }
  }
}

template <class V, PreActivation kForm>
void StrassenRowsForm(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  const bool operands = out.operands[0] != nullptr, dot = out.w_dot != nullptr;
  if (operands && dot) return StrassenRowsT<V, kForm, true, true>(n, width, in, out);
  if (operands) return StrassenRowsT<V, kForm, true, false>(n, width, in, out);
  if (dot) return StrassenRowsT<V, kForm, false, true>(n, width, in, out);
  StrassenRowsT<V, kForm, false, false>(n, width, in, out);
}

template <class V>
void StrassenRows(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  if (in.rows.form == PreActivation::kFirst) {
    return StrassenRowsForm<V, PreActivation::kFirst>(n, width, in, out);
  }
  StrassenRowsForm<V, PreActivation::kFolded>(n, width, in, out);
}

// gelu'(x) from s = sigmoid(2u) = 0.5 (1 + tanh u): 1 - tanh^2 u = 4 s (1 - s), so
// gelu'(x) = s + 2 x s (1 - s) u'(x), u' = c (1 + 3k x^2). h as GeluU computes it, so the
// inference paths give the same bits.
template <class V, int U>
inline void GeluAndDerivativeU(const typename V::Reg (&x)[U], typename V::Reg (&h)[U],
                               typename V::Reg (&d)[U]) {
  constexpr float kC = 0.7978845608028654f;
  typename V::Reg x2[U], y[U], den[U];
  GeluArgU<V, U>(x, x2, y);
  OnePlusExpU<V, U>(y, den);
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    h[u] = V::Div(x[u], den[u]);
    const typename V::Reg s = V::Div(V::Set1(1.0f), den[u]);
    const typename V::Reg du = V::Fmadd(V::Set1(3.0f * kC * 0.044715f), x2[u], V::Set1(kC));
    const typename V::Reg s1 = V::Fnmadd(s, s, s);  // s (1 - s)
    d[u] = V::Fmadd(V::Mul(V::Add(x[u], x[u]), s1), du, s);
  }
}

// U vectors of one row of LayerRows from j, `count` lanes in the row in the last.
template <class V, int U>
inline void LayerColumns(int j, int count, const float* zi, float* h, float* dg, std::uint16_t* h16,
                         typename V::Reg& sum, typename V::Reg& sq) {
  constexpr int L = V::kLanes;
  typename V::Reg x[U], hv[U], d[U];
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) x[u] = LoadLanes<V>(count, zi + j + L * u);
  if (dg != nullptr) {
    GeluAndDerivativeU<V, U>(x, hv, d);
  } else {
    GeluU<V, U>(x);
#pragma GCC unroll 4
    for (int u = 0; u < U; ++u) hv[u] = x[u];
  }
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    if (dg != nullptr) StoreLanes<V>(count, dg + j + L * u, d[u]);
    if (count < L) hv[u] = V::Keep(V::First(count), hv[u]);
    StoreLanes<V>(count, h + j + L * u, hv[u]);
    if (h16 != nullptr) V::StoreBf16(h16 + j + L * u, count, V::RoundBf16(hv[u]));
    sum = V::Add(sum, hv[u]);
    sq = V::Fmadd(hv[u], hv[u], sq);
  }
}

template <class V>
void LayerRows(int n, int width, const float* z, const GeluLayerNormOut& out) {
  using Reg = typename V::Reg;
  constexpr int L = V::kLanes;
  const int full = width / L * L;
  for (int i = 0; i < n; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    const float* zi = z + off;
    float* h = out.h + off;
    float* dg = out.dgelu != nullptr ? out.dgelu + off : nullptr;
    std::uint16_t* h16 =
        out.h16 != nullptr ? out.h16 + static_cast<std::size_t>(i) * out.ld16 : nullptr;
    // Without LayerNorm GELU's output is the layer's: rounded to bf16 as it is stored.
    std::uint16_t* gelu16 = out.gamma == nullptr ? h16 : nullptr;
    Reg sum = V::Zero(), sq = V::Zero();
    int j0 = 0;
    for (; j0 + 4 * L <= full; j0 += 4 * L) LayerColumns<V, 4>(j0, L, zi, h, dg, gelu16, sum, sq);
    for (; j0 < full; j0 += L) LayerColumns<V, 1>(j0, L, zi, h, dg, gelu16, sum, sq);
    if (full < width) LayerColumns<V, 1>(full, width - full, zi, h, dg, gelu16, sum, sq);
    if (h16 != nullptr) {
      for (int c = width; c < out.ld16; ++c) h16[c] = 0;  // the pad column the pairs read
    }
    if (out.gamma == nullptr) continue;
    float mean, rstd;
    RowStats<V>(sum, sq, width, &mean, &rstd);
    const Reg vmean = V::Set1(mean);
    if (out.rstd != nullptr) out.rstd[i] = rstd;
    const Reg vrstd = V::Set1(rstd);
    float* xh = out.xhat != nullptr ? out.xhat + off : nullptr;
    for (int j = 0; j < width; j += L) {
      const int count = width - j;
      const Reg x = V::Mul(V::Sub(LoadLanes<V>(count, h + j), vmean), vrstd);
      if (xh != nullptr) StoreLanes<V>(count, xh + j, x);
      const Reg y =
          V::Fmadd(LoadLanes<V>(count, out.gamma + j), x, LoadLanes<V>(count, out.beta + j));
      if (h16 != nullptr) {
        V::StoreBf16(h16 + j, count, V::RoundBf16(y));
      } else {
        StoreLanes<V>(count, h + j, y);
      }
    }
  }
}

template <class V>
void LayerBackRows(int n, int width, float* g, const GeluLayerNormGrad& in) {
  using Reg = typename V::Reg;
  constexpr int L = V::kLanes;
  for (int i = 0; i < n; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    float* gi = g + off;
    const float* dg = in.dgelu + off;
    if (in.gamma == nullptr) {
      for (int j = 0; j < width; j += L) {
        const int count = width - j;
        const Reg dz = V::Mul(LoadLanes<V>(count, gi + j), LoadLanes<V>(count, dg + j));
        StoreLanes<V>(count, gi + j, dz);
        if (in.db != nullptr) {
          StoreLanes<V>(count, in.db + j, V::Add(LoadLanes<V>(count, in.db + j), dz));
        }
      }
      continue;
    }
    const float* xh = in.xhat + off;
    // Pass 1: the parameter gradients and the two row means.
    Reg sg = V::Zero(), sgx = V::Zero();
    for (int j = 0; j < width; j += L) {
      const int count = width - j;
      const Reg dy = LoadLanes<V>(count, gi + j);
      const Reg x = LoadLanes<V>(count, xh + j);
      if (in.db != nullptr) {
        StoreLanes<V>(count, in.dgamma + j, V::Fmadd(dy, x, LoadLanes<V>(count, in.dgamma + j)));
        StoreLanes<V>(count, in.dbeta + j, V::Add(dy, LoadLanes<V>(count, in.dbeta + j)));
      }
      const Reg gg = V::Mul(dy, LoadLanes<V>(count, in.gamma + j));
      sg = V::Add(sg, gg);
      sgx = V::Fmadd(gg, x, sgx);
    }
    const Reg mg = V::Set1(V::ReduceAdd(sg) / static_cast<float>(width));
    const Reg mgx = V::Set1(V::ReduceAdd(sgx) / static_cast<float>(width));
    const Reg rstd = V::Set1(in.rstd[i]);
    // Pass 2: dL/dz = rstd (dy gamma - mean_g - xhat mean_gx) gelu'(z).
    for (int j = 0; j < width; j += L) {
      const int count = width - j;
      const Reg gg = V::Mul(LoadLanes<V>(count, gi + j), LoadLanes<V>(count, in.gamma + j));
      const Reg dx = V::Mul(rstd, V::Fnmadd(LoadLanes<V>(count, xh + j), mgx, V::Sub(gg, mg)));
      const Reg dz = V::Mul(dx, LoadLanes<V>(count, dg + j));
      StoreLanes<V>(count, gi + j, dz);
      if (in.db != nullptr) {
        StoreLanes<V>(count, in.db + j, V::Add(LoadLanes<V>(count, in.db + j), dz));
      }
    }
  }
}

// The set's passes, for TailKernelsFor (gelu_tail.h): a constant table, so asking for a set's
// table runs none of its code.
template <class V, bool kStrassenPays>
const TailKernels& KernelsOf() {
  static constexpr TailKernels kKernels{
      .rows = &Rows<V>,
      .layer_rows = &LayerRows<V>,
      .layer_back_rows = &LayerBackRows<V>,
      .strassen_rows = &StrassenRows<V>,
      .strassen_pays = kStrassenPays,
  };
  return kKernels;
}

}  // namespace dfc::nn::gelu_tail_internal::simd_tail
