// GeluTailRows's, StrassenTailRows's and GeluLayerNormRows's AVX-512 paths (gelu_tail.h). Compiled
// with AVX-512 flags whatever DFC_NATIVE says (common/CMakeLists.txt); handed out only after
// checking the CPU.
//
// gelu(x) = x / (1 + exp(-2u)), u = sqrt(2/pi) (x + 0.044715 x^3): the tanh form rewritten
// (0.5 (1 + tanh u) = sigmoid(2u)), which has no cancellation for negative x and costs one exp and
// one division. exp by Cody-Waite range reduction and Cephes's degree-5 polynomial for e^r on
// |r| <= ln2 / 2 (relative error about 1e-7), scaled by 2^m with scalef.
#include <immintrin.h>

#include <cmath>
#include <cstddef>
#include <initializer_list>

#include "common/nn/gelu_tail.h"
#include "common/nn/strassen.h"

namespace dfc::nn::gelu_tail_internal {
namespace {

// kLayerNormEps<float> (layer_norm.h), which is not included here: its Eigen code must not be
// compiled with AVX-512 flags into a portable build.
constexpr float kEps = 1e-6f;

inline __mmask16 TailMask(int count) {
  return count >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << count) - 1);
}

// LayerNorm's row statistics from the row's sums of h and h^2: E[h^2] - E[h]^2, clamped at 0.
inline void RowStats(__m512 sum, __m512 sq, int width, float* mean, float* rstd) {
  const float m = _mm512_reduce_add_ps(sum) / static_cast<float>(width);
  float var = _mm512_reduce_add_ps(sq) / static_cast<float>(width) - m * m;
  var = var > 0.0f ? var : 0.0f;
  *mean = m;
  *rstd = 1.0f / std::sqrt(var + kEps);
}

// The helpers below work on U vectors at once, each step done for all U before the next: one
// vector's chain (~60 cycles of dependent latency through the exp and the division) leaves the FP
// scheduler too few independent operations to fill both FMA pipes, so the row loops interleave
// four vectors' chains in program order (the tail 20 % faster in isolation: 0.26 against 0.32
// ns per value, 112 x 512 from L2). U = 1 serves the ragged last vector with the same operations,
// so every path gives the same bits.

// y = -2u = x (-2c - 2ck x^2), c = sqrt(2/pi), k = 0.044715; x2 = x^2 kept for gelu'.
template <int U>
inline void GeluArgU(const __m512 (&x)[U], __m512 (&x2)[U], __m512 (&y)[U]) {
  constexpr float kC = 0.7978845608028654f;
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    x2[u] = _mm512_mul_ps(x[u], x[u]);
    y[u] = _mm512_mul_ps(x[u], _mm512_fmadd_ps(_mm512_set1_ps(-2.0f * kC * 0.044715f), x2[u],
                                               _mm512_set1_ps(-2.0f * kC)));
  }
}

// den = 1 + exp(y). No clamp needed: scalef saturates, so exp(y) is +inf for large y (x / inf =
// -0, gelu's limit for x -> -inf) and 0 for very negative y (x / 1 = x); NaN gives NaN.
template <int U>
inline void OnePlusExpU(const __m512 (&y)[U], __m512 (&den)[U]) {
  __m512 m[U], r[U];
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    m[u] = _mm512_roundscale_ps(_mm512_mul_ps(y[u], _mm512_set1_ps(1.44269504088896341f)),
                                _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  }
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    r[u] = _mm512_fnmadd_ps(m[u], _mm512_set1_ps(0.693359375f), y[u]);
    r[u] = _mm512_fnmadd_ps(m[u], _mm512_set1_ps(-2.12194440e-4f), r[u]);
    den[u] = _mm512_set1_ps(1.9875691500e-4f);
  }
  for (const float c :
       {1.3981999507e-3f, 8.3334519073e-3f, 4.1665795894e-2f, 1.6666665459e-1f, 5.0000001201e-1f}) {
#pragma GCC unroll 4
    for (int u = 0; u < U; ++u) den[u] = _mm512_fmadd_ps(den[u], r[u], _mm512_set1_ps(c));
  }
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    den[u] = _mm512_fmadd_ps(den[u], _mm512_mul_ps(r[u], r[u]),
                             _mm512_add_ps(r[u], _mm512_set1_ps(1.0f)));
    den[u] = _mm512_add_ps(_mm512_set1_ps(1.0f), _mm512_scalef_ps(den[u], m[u]));
  }
}

// v <- gelu(v), in place.
template <int U>
inline void GeluU(__m512 (&v)[U]) {
  __m512 x2[U], y[U], den[U];
  GeluArgU<U>(v, x2, y);
  OnePlusExpU<U>(y, den);
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) v[u] = _mm512_div_ps(v[u], den[u]);
}

// U vectors of 16 columns from j (lanes outside `mask` read as 0 and are not stored; only the
// ragged last vector, U = 1, has a partial mask).
template <int U, PreActivation kForm, bool kStats, bool kDot>
inline void Columns(int width, int j, __mmask16 mask, const float* a, const float* xi,
                    __m512 m_prev, __m512 r_prev, const GeluTailIn& in, const GeluTailOut& out,
                    float* g, __m512& sum, __m512& sq, __m512& dot) {
  __m512 z[U];
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    const int c = j + 16 * u;
    z[u] = _mm512_maskz_loadu_ps(mask, a + c);
    if constexpr (kForm == PreActivation::kFirst) {
      z[u] = _mm512_fmadd_ps(_mm512_set1_ps(in.t), _mm512_maskz_loadu_ps(mask, in.wt + c), z[u]);
      for (int d = 0; d < in.x_dim; ++d) {
        z[u] = _mm512_fmadd_ps(
            _mm512_set1_ps(xi[d]),
            _mm512_maskz_loadu_ps(mask, in.wx + static_cast<std::size_t>(d) * width + c), z[u]);
      }
    } else if constexpr (kForm == PreActivation::kFolded) {
      const __m512 c1 = _mm512_maskz_loadu_ps(mask, in.c1 + c);
      const __m512 c2 = _mm512_maskz_loadu_ps(mask, in.c2 + c);
      z[u] = _mm512_fmadd_ps(r_prev, _mm512_fnmadd_ps(m_prev, c1, z[u]), c2);
    }
  }
  GeluU<U>(z);
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    const int c = j + 16 * u;
    const __m512 h = _mm512_maskz_mov_ps(mask, z[u]);  // lanes past the row: 0
    _mm512_mask_storeu_ps(g + c, mask, h);
    if constexpr (kStats) {
      sum = _mm512_add_ps(sum, h);
      sq = _mm512_fmadd_ps(h, h, sq);
    }
    if constexpr (kDot) dot = _mm512_fmadd_ps(h, _mm512_maskz_loadu_ps(mask, out.w_dot + c), dot);
  }
}

template <PreActivation kForm, bool kStats, bool kDot>
void RowsT(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  for (int i = 0; i < n; ++i) {
    const float* a = in.acc + static_cast<std::size_t>(i) * in.ld;
    float* g = out.g + static_cast<std::size_t>(i) * width;
    const float* xi =
        kForm == PreActivation::kFirst ? in.x + static_cast<std::size_t>(i) * in.x_dim : nullptr;
    const __m512 m_prev = _mm512_set1_ps(kForm == PreActivation::kFolded ? in.mean_prev[i] : 0);
    const __m512 r_prev = _mm512_set1_ps(kForm == PreActivation::kFolded ? in.rstd_prev[i] : 0);
    __m512 sum = _mm512_setzero_ps(), sq = _mm512_setzero_ps(), dot = _mm512_setzero_ps();
    int j = 0;
    for (; j + 64 <= width; j += 64) {
      Columns<4, kForm, kStats, kDot>(width, j, 0xFFFF, a, xi, m_prev, r_prev, in, out, g, sum, sq,
                                      dot);
    }
    for (; j + 16 <= width; j += 16) {
      Columns<1, kForm, kStats, kDot>(width, j, 0xFFFF, a, xi, m_prev, r_prev, in, out, g, sum, sq,
                                      dot);
    }
    if (j < width) {
      Columns<1, kForm, kStats, kDot>(width, j, TailMask(width - j), a, xi, m_prev, r_prev, in, out,
                                      g, sum, sq, dot);
    }
    if constexpr (kStats) {
      RowStats(sum, sq, width, out.mean + i, out.rstd + i);
    }
    if constexpr (kDot) out.dot[i] = _mm512_reduce_add_ps(dot);
  }
}

template <PreActivation kForm>
void RowsForm(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  const bool stats = out.mean != nullptr, dot = out.w_dot != nullptr;
  if (stats && dot) return RowsT<kForm, true, true>(n, width, in, out);
  if (stats) return RowsT<kForm, true, false>(n, width, in, out);
  if (dot) return RowsT<kForm, false, true>(n, width, in, out);
  RowsT<kForm, false, false>(n, width, in, out);
}

void Rows(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  switch (in.form) {
    case PreActivation::kFirst:
      return RowsForm<PreActivation::kFirst>(n, width, in, out);
    case PreActivation::kPlain:
      return RowsForm<PreActivation::kPlain>(n, width, in, out);
    case PreActivation::kFolded:
      return RowsForm<PreActivation::kFolded>(n, width, in, out);
  }
}

// StrassenTailRows (gelu_tail.h): one row pair (i, i + h) at a time; at each column step j < w2
// the four values (i, j), (i, j + w2), (i + h, j), (i + h, j + w2), i.e. C11, C12, C21, C22, go
// through GeluU<4> together and leave as the next layer's seven operands.

template <PreActivation kForm, bool kOperands, bool kDot>
void StrassenRowsT(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  const GeluTailIn& r = in.rows;
  const int h = (n + 1) / 2, w2 = width / 2;
  for (int i = 0; i < h; ++i) {
    const int ib = i + h;
    const bool bottom = ib < n;
    const std::size_t o = static_cast<std::size_t>(i) * w2;
    __m512 m_prev[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
    __m512 r_prev[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
    const float* base[2] = {nullptr, nullptr};
    const float* xi[2] = {nullptr, nullptr};
    if constexpr (kForm == PreActivation::kFolded) {
      m_prev[0] = _mm512_set1_ps(r.mean_prev[i]);
      r_prev[0] = _mm512_set1_ps(r.rstd_prev[i]);
      if (bottom) {
        m_prev[1] = _mm512_set1_ps(r.mean_prev[ib]);
        r_prev[1] = _mm512_set1_ps(r.rstd_prev[ib]);
      }
    } else {
      base[0] = r.acc + static_cast<std::size_t>(i) * r.ld;
      xi[0] = r.x + static_cast<std::size_t>(i) * r.x_dim;
      base[1] = bottom ? r.acc + static_cast<std::size_t>(ib) * r.ld : nullptr;
      xi[1] = bottom ? r.x + static_cast<std::size_t>(ib) * r.x_dim : nullptr;
    }
    __m512 sum[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
    __m512 sq[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
    __m512 dot[2] = {_mm512_setzero_ps(), _mm512_setzero_ps()};
    for (int j = 0; j < w2; j += 16) {
      __m512 z[4];  // C11, C12 (row i), C21, C22 (row i + h)
      if constexpr (kForm == PreActivation::kFolded) {
        __m512 p[7];
#pragma GCC unroll 7
        for (int q = 0; q < 7; ++q) p[q] = _mm512_loadu_ps(in.m[q] + o + j);
        z[0] = _mm512_add_ps(_mm512_sub_ps(_mm512_add_ps(p[0], p[3]), p[4]), p[6]);
        z[1] = _mm512_add_ps(p[2], p[4]);
        z[2] = _mm512_add_ps(p[1], p[3]);
        z[3] = _mm512_add_ps(_mm512_add_ps(_mm512_sub_ps(p[0], p[1]), p[2]), p[5]);
#pragma GCC unroll 4
        for (int u = 0; u < 4; ++u) {
          const int c = j + (u & 1) * w2;
          z[u] = _mm512_fmadd_ps(r_prev[u >> 1],
                                 _mm512_fnmadd_ps(m_prev[u >> 1], _mm512_loadu_ps(r.c1 + c), z[u]),
                                 _mm512_loadu_ps(r.c2 + c));
        }
      } else {
#pragma GCC unroll 4
        for (int u = 0; u < 4; ++u) {
          const int c = j + (u & 1) * w2, row = u >> 1;
          if (base[row] == nullptr) {
            z[u] = _mm512_setzero_ps();
            continue;
          }
          z[u] = _mm512_fmadd_ps(_mm512_set1_ps(r.t), _mm512_loadu_ps(r.wt + c),
                                 _mm512_loadu_ps(base[row] + c));
          for (int d = 0; d < r.x_dim; ++d) {
            z[u] = _mm512_fmadd_ps(_mm512_set1_ps(xi[row][d]),
                                   _mm512_loadu_ps(r.wx + static_cast<std::size_t>(d) * width + c),
                                   z[u]);
          }
        }
      }
      GeluU<4>(z);
      if (!bottom) z[2] = z[3] = _mm512_setzero_ps();
#pragma GCC unroll 4
      for (int u = 0; u < 4; ++u) {
        sum[u >> 1] = _mm512_add_ps(sum[u >> 1], z[u]);
        sq[u >> 1] = _mm512_fmadd_ps(z[u], z[u], sq[u >> 1]);
        if constexpr (kDot) {
          dot[u >> 1] =
              _mm512_fmadd_ps(z[u], _mm512_loadu_ps(out.w_dot + j + (u & 1) * w2), dot[u >> 1]);
        }
      }
      if constexpr (kOperands) {
        float* const* a = out.operands;
        _mm512_storeu_ps(a[kA11] + o + j, z[0]);
        _mm512_storeu_ps(a[kA22] + o + j, z[3]);
        _mm512_storeu_ps(a[kA11PlusA22] + o + j, _mm512_add_ps(z[0], z[3]));
        _mm512_storeu_ps(a[kA21PlusA22] + o + j, _mm512_add_ps(z[2], z[3]));
        _mm512_storeu_ps(a[kA11PlusA12] + o + j, _mm512_add_ps(z[0], z[1]));
        _mm512_storeu_ps(a[kA21MinusA11] + o + j, _mm512_sub_ps(z[2], z[0]));
        _mm512_storeu_ps(a[kA12MinusA22] + o + j, _mm512_sub_ps(z[1], z[3]));
      }
    }
    RowStats(sum[0], sq[0], width, out.mean + i, out.rstd + i);
    if constexpr (kDot) out.dot[i] = _mm512_reduce_add_ps(dot[0]);
    if (bottom) {
      RowStats(sum[1], sq[1], width, out.mean + ib, out.rstd + ib);
      if constexpr (kDot) out.dot[ib] = _mm512_reduce_add_ps(dot[1]);
    }
  }
}

template <PreActivation kForm>
void StrassenRowsForm(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  const bool operands = out.operands[0] != nullptr, dot = out.w_dot != nullptr;
  if (operands && dot) return StrassenRowsT<kForm, true, true>(n, width, in, out);
  if (operands) return StrassenRowsT<kForm, true, false>(n, width, in, out);
  if (dot) return StrassenRowsT<kForm, false, true>(n, width, in, out);
  StrassenRowsT<kForm, false, false>(n, width, in, out);
}

void StrassenRows(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  if (in.rows.form == PreActivation::kFirst) {
    return StrassenRowsForm<PreActivation::kFirst>(n, width, in, out);
  }
  StrassenRowsForm<PreActivation::kFolded>(n, width, in, out);
}

// gelu'(x) from s = sigmoid(2u) = 0.5 (1 + tanh u): 1 - tanh^2 u = 4 s (1 - s), so
// gelu'(x) = s + 2 x s (1 - s) u'(x), u' = c (1 + 3k x^2). h as GeluU computes it, so the
// inference paths give the same bits.
template <int U>
inline void GeluAndDerivativeU(const __m512 (&x)[U], __m512 (&h)[U], __m512 (&d)[U]) {
  constexpr float kC = 0.7978845608028654f;
  __m512 x2[U], y[U], den[U];
  GeluArgU<U>(x, x2, y);
  OnePlusExpU<U>(y, den);
#pragma GCC unroll 4
  for (int u = 0; u < U; ++u) {
    h[u] = _mm512_div_ps(x[u], den[u]);
    const __m512 s = _mm512_div_ps(_mm512_set1_ps(1.0f), den[u]);
    const __m512 du =
        _mm512_fmadd_ps(_mm512_set1_ps(3.0f * kC * 0.044715f), x2[u], _mm512_set1_ps(kC));  // u'
    const __m512 s1 = _mm512_fnmadd_ps(s, s, s);  // s (1 - s)
    d[u] = _mm512_fmadd_ps(_mm512_mul_ps(_mm512_add_ps(x[u], x[u]), s1), du, s);
  }
}

void LayerRows(int n, int width, const float* z, const GeluLayerNormOut& out) {
  const int full = width / 16 * 16;
  const __mmask16 tail = TailMask(width - full);
  for (int i = 0; i < n; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    const float* zi = z + off;
    float* h = out.h + off;
    float* dg = out.dgelu != nullptr ? out.dgelu + off : nullptr;
    __m512 sum = _mm512_setzero_ps(), sq = _mm512_setzero_ps();
    // U vectors from j (the last, ragged one alone with its mask; lanes past the row are 0).
    auto gelu = [&]<int U>(int j, __mmask16 mask) {
      __m512 x[U], hv[U], d[U];
#pragma GCC unroll 4
      for (int u = 0; u < U; ++u) x[u] = _mm512_maskz_loadu_ps(mask, zi + j + 16 * u);
      if (dg != nullptr) {
        GeluAndDerivativeU<U>(x, hv, d);
      } else {
        GeluU<U>(x);
#pragma GCC unroll 4
        for (int u = 0; u < U; ++u) hv[u] = x[u];
      }
#pragma GCC unroll 4
      for (int u = 0; u < U; ++u) {
        if (dg != nullptr) _mm512_mask_storeu_ps(dg + j + 16 * u, mask, d[u]);
        hv[u] = _mm512_maskz_mov_ps(mask, hv[u]);
        _mm512_mask_storeu_ps(h + j + 16 * u, mask, hv[u]);
        sum = _mm512_add_ps(sum, hv[u]);
        sq = _mm512_fmadd_ps(hv[u], hv[u], sq);
      }
    };
    int j0 = 0;
    for (; j0 + 64 <= full; j0 += 64) gelu.template operator()<4>(j0, 0xFFFF);
    for (; j0 < full; j0 += 16) gelu.template operator()<1>(j0, 0xFFFF);
    if (full < width) gelu.template operator()<1>(full, tail);
    if (out.gamma == nullptr) continue;
    float mean, rstd;
    RowStats(sum, sq, width, &mean, &rstd);
    const __m512 vmean = _mm512_set1_ps(mean);
    if (out.rstd != nullptr) out.rstd[i] = rstd;
    const __m512 vrstd = _mm512_set1_ps(rstd);
    float* xh = out.xhat != nullptr ? out.xhat + off : nullptr;
    for (int j = 0; j < width; j += 16) {
      const __mmask16 mask = j < full ? static_cast<__mmask16>(0xFFFF) : tail;
      const __m512 x =
          _mm512_mul_ps(_mm512_sub_ps(_mm512_maskz_loadu_ps(mask, h + j), vmean), vrstd);
      if (xh != nullptr) _mm512_mask_storeu_ps(xh + j, mask, x);
      const __m512 y = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(mask, out.gamma + j), x,
                                       _mm512_maskz_loadu_ps(mask, out.beta + j));
      _mm512_mask_storeu_ps(h + j, mask, y);
    }
  }
}

void LayerBackRows(int n, int width, float* g, const GeluLayerNormGrad& in) {
  const int full = width / 16 * 16;
  const __mmask16 tail = TailMask(width - full);
  auto mask_at = [&](int j) { return j < full ? static_cast<__mmask16>(0xFFFF) : tail; };
  for (int i = 0; i < n; ++i) {
    const std::size_t off = static_cast<std::size_t>(i) * width;
    float* gi = g + off;
    const float* dg = in.dgelu + off;
    if (in.gamma == nullptr) {
      for (int j = 0; j < width; j += 16) {
        const __mmask16 mask = mask_at(j);
        const __m512 dz =
            _mm512_mul_ps(_mm512_maskz_loadu_ps(mask, gi + j), _mm512_maskz_loadu_ps(mask, dg + j));
        _mm512_mask_storeu_ps(gi + j, mask, dz);
        if (in.db != nullptr) {
          _mm512_mask_storeu_ps(in.db + j, mask,
                                _mm512_add_ps(_mm512_maskz_loadu_ps(mask, in.db + j), dz));
        }
      }
      continue;
    }
    const float* xh = in.xhat + off;
    // Pass 1: the parameter gradients and the two row means.
    __m512 sg = _mm512_setzero_ps(), sgx = _mm512_setzero_ps();
    for (int j = 0; j < width; j += 16) {
      const __mmask16 mask = mask_at(j);
      const __m512 dy = _mm512_maskz_loadu_ps(mask, gi + j);
      const __m512 x = _mm512_maskz_loadu_ps(mask, xh + j);
      if (in.db != nullptr) {
        _mm512_mask_storeu_ps(in.dgamma + j, mask,
                              _mm512_fmadd_ps(dy, x, _mm512_maskz_loadu_ps(mask, in.dgamma + j)));
        _mm512_mask_storeu_ps(in.dbeta + j, mask,
                              _mm512_add_ps(dy, _mm512_maskz_loadu_ps(mask, in.dbeta + j)));
      }
      const __m512 gg = _mm512_mul_ps(dy, _mm512_maskz_loadu_ps(mask, in.gamma + j));
      sg = _mm512_add_ps(sg, gg);
      sgx = _mm512_fmadd_ps(gg, x, sgx);
    }
    const __m512 mg = _mm512_set1_ps(_mm512_reduce_add_ps(sg) / static_cast<float>(width));
    const __m512 mgx = _mm512_set1_ps(_mm512_reduce_add_ps(sgx) / static_cast<float>(width));
    const __m512 rstd = _mm512_set1_ps(in.rstd[i]);
    // Pass 2: dL/dz = rstd (dy gamma - mean_g - xhat mean_gx) gelu'(z).
    for (int j = 0; j < width; j += 16) {
      const __mmask16 mask = mask_at(j);
      const __m512 gg = _mm512_mul_ps(_mm512_maskz_loadu_ps(mask, gi + j),
                                      _mm512_maskz_loadu_ps(mask, in.gamma + j));
      const __m512 dx = _mm512_mul_ps(
          rstd, _mm512_fnmadd_ps(_mm512_maskz_loadu_ps(mask, xh + j), mgx, _mm512_sub_ps(gg, mg)));
      const __m512 dz = _mm512_mul_ps(dx, _mm512_maskz_loadu_ps(mask, dg + j));
      _mm512_mask_storeu_ps(gi + j, mask, dz);
      if (in.db != nullptr) {
        _mm512_mask_storeu_ps(in.db + j, mask,
                              _mm512_add_ps(_mm512_maskz_loadu_ps(mask, in.db + j), dz));
      }
    }
  }
}

bool HasAvx512() { return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq"); }

}  // namespace

LayerBackRowsFn Avx512LayerBackRows() { return HasAvx512() ? &LayerBackRows : nullptr; }

LayerRowsFn Avx512LayerRows() { return HasAvx512() ? &LayerRows : nullptr; }

StrassenRowsFn Avx512StrassenRows() { return HasAvx512() ? &StrassenRows : nullptr; }

RowsFn Avx512Rows() { return HasAvx512() ? &Rows : nullptr; }

}  // namespace dfc::nn::gelu_tail_internal
