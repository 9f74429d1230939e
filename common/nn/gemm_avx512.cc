// Sgemm's AVX-512 kernels: the 14x32 packed micro-kernel and the few-row (m <= 4) direct kernel.
// This file alone is compiled with -mavx512f/dq/bw/vl -mfma (common/CMakeLists.txt), so a portable
// build still has it; gemm.cc calls into it only after __builtin_cpu_supports("avx512f").
#include <immintrin.h>

#include "common/nn/gemm_kernels.h"

namespace dfc::nn::gemm_internal {
namespace {

constexpr int kMr = 14;
constexpr int kNr = 32;

// Lanes [0, count) set, count clamped to [0, 16].
inline __mmask16 LaneMask(int count) {
  if (count >= 16) return 0xFFFF;
  if (count <= 0) return 0;
  return static_cast<__mmask16>((1u << count) - 1);
}

// out = alpha * acc + beta * c + bias, masked to `mask`; beta == 0 never loads c.
inline void StoreVector(__m512 acc, __mmask16 mask, __m512 alpha, float beta, const float* bias,
                        float* c) {
  __m512 v = _mm512_mul_ps(alpha, acc);
  if (beta != 0.0f) v = _mm512_fmadd_ps(_mm512_set1_ps(beta), _mm512_maskz_loadu_ps(mask, c), v);
  if (bias != nullptr) v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(mask, bias));
  _mm512_mask_storeu_ps(c, mask, v);
}

// The 14x32 micro-kernel: 28 zmm accumulators (14 rows x 2 vectors), 2 for the B row, and the A
// values are broadcast straight from memory into the FMAs (vfmadd231ps zmm, zmm, m32{1to16}), so
// each k step is 2 vector loads + 14 broadcast loads for 28 FMAs: FMA-bound on Zen 5 (2 FMA and 2
// or more loads per cycle), and 28 independent chains cover the 4-cycle FMA latency 3.5 times over.
// R < 14 instances serve the bottom edge of C. kDirect: A read in place, row r at a + r * lda
// (SgemmPackedSerial's row blocks, already in L2); else a packed micro-panel of stride kMr. Both
// forms make the same FMAs in the same order, so the same bits.
template <int R, bool kDirect>
void Kernel14x32T(int kc, const float* a, long lda, const float* b, int cols, float alpha,
                  float beta, const float* bias, float* c, int ldc) {
  __m512 acc0[R], acc1[R];
#pragma GCC unroll 14
  for (int r = 0; r < R; ++r) {
    // C is touched only at the end; fetching its lines now hides the miss behind the k loop.
    __builtin_prefetch(c + static_cast<long>(r) * ldc, 1, 3);
    __builtin_prefetch(c + static_cast<long>(r) * ldc + 16, 1, 3);
    acc0[r] = _mm512_setzero_ps();
    acc1[r] = _mm512_setzero_ps();
  }
  const float* a7 = a + 7 * lda;  // kDirect: a second base for rows 7-13
  for (int p = 0; p < kc; ++p) {
    const __m512 b0 = _mm512_load_ps(b);
    const __m512 b1 = _mm512_load_ps(b + 16);
#pragma GCC unroll 14
    for (int r = 0; r < R; ++r) {
      float value;
      if constexpr (kDirect) {
        value = (r < 7 ? a + r * lda : a7 + (r - 7) * lda)[p];
      } else {
        value = a[r];
      }
      const __m512 av = _mm512_set1_ps(value);
      acc0[r] = _mm512_fmadd_ps(av, b0, acc0[r]);
      acc1[r] = _mm512_fmadd_ps(av, b1, acc1[r]);
    }
    if constexpr (!kDirect) a += kMr;
    b += kNr;
  }
  const __mmask16 m0 = LaneMask(cols);
  const __mmask16 m1 = LaneMask(cols - 16);
  const __m512 valpha = _mm512_set1_ps(alpha);
  const float* bias1 = bias != nullptr ? bias + 16 : nullptr;
#pragma GCC unroll 14
  for (int r = 0; r < R; ++r) {
    float* cr = c + static_cast<long>(r) * ldc;
    StoreVector(acc0[r], m0, valpha, beta, bias, cr);
    StoreVector(acc1[r], m1, valpha, beta, bias1, cr + 16);
  }
}

template <int R>
void Kernel14x32(int kc, const float* a, const float* b, int cols, float alpha, float beta,
                 const float* bias, float* c, int ldc) {
  Kernel14x32T<R, false>(kc, a, 0, b, cols, alpha, beta, bias, c, ldc);
}

template <int R>
void Kernel14x32Direct(int kc, const float* a, long lda, const float* b, int cols, float alpha,
                       float beta, const float* bias, float* c, int ldc) {
  Kernel14x32T<R, true>(kc, a, lda, b, cols, alpha, beta, bias, c, ldc);
}

void MicroDirect14x32(int kc, const float* a, long lda, const float* b, int rows, int cols,
                      float alpha, float beta, const float* bias, float* c, int ldc) {
  using Fn =
      void (*)(int, const float*, long, const float*, int, float, float, const float*, float*, int);
  static constexpr Fn kTable[] = {nullptr,
                                  &Kernel14x32Direct<1>,
                                  &Kernel14x32Direct<2>,
                                  &Kernel14x32Direct<3>,
                                  &Kernel14x32Direct<4>,
                                  &Kernel14x32Direct<5>,
                                  &Kernel14x32Direct<6>,
                                  &Kernel14x32Direct<7>,
                                  &Kernel14x32Direct<8>,
                                  &Kernel14x32Direct<9>,
                                  &Kernel14x32Direct<10>,
                                  &Kernel14x32Direct<11>,
                                  &Kernel14x32Direct<12>,
                                  &Kernel14x32Direct<13>,
                                  &Kernel14x32Direct<14>};
  if (rows == kMr) {
    Kernel14x32Direct<kMr>(kc, a, lda, b, cols, alpha, beta, bias, c, ldc);
  } else {
    kTable[rows](kc, a, lda, b, cols, alpha, beta, bias, c, ldc);
  }
}

using RowKernelFn = void (*)(int kc, const float* a, const float* b, int cols, float alpha,
                             float beta, const float* bias, float* c, int ldc);

void Micro14x32(int kc, const float* a, const float* b, int rows, int cols, float alpha, float beta,
                const float* bias, float* c, int ldc) {
  static constexpr RowKernelFn kTable[] = {
      nullptr,          &Kernel14x32<1>,  &Kernel14x32<2>,  &Kernel14x32<3>,  &Kernel14x32<4>,
      &Kernel14x32<5>,  &Kernel14x32<6>,  &Kernel14x32<7>,  &Kernel14x32<8>,  &Kernel14x32<9>,
      &Kernel14x32<10>, &Kernel14x32<11>, &Kernel14x32<12>, &Kernel14x32<13>, &Kernel14x32<14>};
  if (rows == kMr) {
    Kernel14x32<kMr>(kc, a, b, cols, alpha, beta, bias, c, ldc);
  } else {
    kTable[rows](kc, a, b, cols, alpha, beta, bias, c, ldc);
  }
}

// Few-row direct kernel: R rows of C, V vectors (16 V columns) per block, R * V <= 16 accumulators.
// B is read straight from its rows (V * 64 contiguous bytes per row and block); the last block
// masks its lanes, and masked-off lanes of a load never fault.
template <int R, int V>
void SmallMBlock(int n, int k, float alpha, const float* a, int a_row_stride, int a_col_stride,
                 const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  const __m512 valpha = _mm512_set1_ps(alpha);
  for (int j0 = 0; j0 < n; j0 += 16 * V) {
    __mmask16 mask[V];
    __m512 acc[R][V];
#pragma GCC unroll 16
    for (int v = 0; v < V; ++v) {
      mask[v] = LaneMask(n - j0 - 16 * v);
#pragma GCC unroll 4
      for (int r = 0; r < R; ++r) acc[r][v] = _mm512_setzero_ps();
    }
    const float* bp = b + j0;
    const float* ap = a;
    if (j0 + 16 * V <= n) {
      for (int p = 0; p < k; ++p) {
        __m512 bv[V];
#pragma GCC unroll 16
        for (int v = 0; v < V; ++v) bv[v] = _mm512_loadu_ps(bp + 16 * v);
#pragma GCC unroll 4
        for (int r = 0; r < R; ++r) {
          const __m512 av = _mm512_set1_ps(ap[static_cast<long>(r) * a_row_stride]);
#pragma GCC unroll 16
          for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fmadd_ps(av, bv[v], acc[r][v]);
        }
        bp += ldb;
        ap += a_col_stride;
      }
    } else {
      for (int p = 0; p < k; ++p) {
        __m512 bv[V];
#pragma GCC unroll 16
        for (int v = 0; v < V; ++v) bv[v] = _mm512_maskz_loadu_ps(mask[v], bp + 16 * v);
#pragma GCC unroll 4
        for (int r = 0; r < R; ++r) {
          const __m512 av = _mm512_set1_ps(ap[static_cast<long>(r) * a_row_stride]);
#pragma GCC unroll 16
          for (int v = 0; v < V; ++v) acc[r][v] = _mm512_fmadd_ps(av, bv[v], acc[r][v]);
        }
        bp += ldb;
        ap += a_col_stride;
      }
    }
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
      for (int v = 0; v < V; ++v) {
        const int j = j0 + 16 * v;
        if (mask[v] == 0) continue;
        StoreVector(acc[r][v], mask[v], valpha, beta, bias != nullptr ? bias + j : nullptr,
                    c + static_cast<long>(r) * ldc + j);
      }
    }
  }
}

void SmallM(int rows, int n, int k, float alpha, const float* a, int a_row_stride, int a_col_stride,
            const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  switch (rows) {
    case 1:
      SmallMBlock<1, 16>(n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
      break;
    case 2:
      SmallMBlock<2, 8>(n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
      break;
    case 3:
      SmallMBlock<3, 4>(n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
      break;
    default:
      SmallMBlock<4, 4>(n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
      break;
  }
}

// In-register transpose of a 16 x 16 block: on return r[j] holds column j of the input rows.
// Three shuffle stages (unpack ps, unpack pd, two 128-bit lane shuffles), 64 shuffles in all.
inline void Transpose16(__m512 r[16]) {
  __m512 t[16], u[16];
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  // u[4i + c], 128-bit lane L: rows 4i..4i+3 at column 4L + c.
  for (int i = 0; i < 4; ++i) {
    const __m512d t0 = _mm512_castps_pd(t[4 * i]), t1 = _mm512_castps_pd(t[4 * i + 1]);
    const __m512d t2 = _mm512_castps_pd(t[4 * i + 2]), t3 = _mm512_castps_pd(t[4 * i + 3]);
    u[4 * i + 0] = _mm512_castpd_ps(_mm512_unpacklo_pd(t0, t2));
    u[4 * i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(t0, t2));
    u[4 * i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(t1, t3));
    u[4 * i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(t1, t3));
  }
  // For each c, a 4 x 4 transpose of 128-bit lanes across u[c], u[4 + c], u[8 + c], u[12 + c].
  for (int c = 0; c < 4; ++c) {
    const __m512 v0 = _mm512_shuffle_f32x4(u[c], u[4 + c], 0x44);
    const __m512 v1 = _mm512_shuffle_f32x4(u[c], u[4 + c], 0xEE);
    const __m512 v2 = _mm512_shuffle_f32x4(u[8 + c], u[12 + c], 0x44);
    const __m512 v3 = _mm512_shuffle_f32x4(u[8 + c], u[12 + c], 0xEE);
    r[c] = _mm512_shuffle_f32x4(v0, v2, 0x88);
    r[4 + c] = _mm512_shuffle_f32x4(v0, v2, 0xDD);
    r[8 + c] = _mm512_shuffle_f32x4(v1, v3, 0x88);
    r[12 + c] = _mm512_shuffle_f32x4(v1, v3, 0xDD);
  }
}

// Packs `rows` (<= 16) source rows of `len` contiguous floats each (row i at src + i * ld) into
// out[p * stride + i] for p < len, i < width (width <= 16; rows past `rows` are zero), i.e. a
// transposing copy 16 columns at a time through Transpose16. This is the packing of op(A) for
// A not transposed (width 14, stride 14) and of op(B) for B transposed (width 16, stride 32).
void PackTransposed(const float* src, long ld, int rows, int len, int width, int stride,
                    float* out) {
  const __mmask16 out_mask = LaneMask(width);
  for (int p0 = 0; p0 < len; p0 += 16) {
    const int cols = len - p0 < 16 ? len - p0 : 16;
    const __mmask16 in_mask = LaneMask(cols);
    __m512 r[16];
    for (int i = 0; i < 16; ++i) {
      r[i] = i < rows ? _mm512_maskz_loadu_ps(in_mask, src + i * ld + p0) : _mm512_setzero_ps();
    }
    Transpose16(r);
    float* dst = out + static_cast<long>(p0) * stride;
    for (int j = 0; j < cols; ++j) _mm512_mask_storeu_ps(dst + j * stride, out_mask, r[j]);
  }
}

void PackARows(const float* a, int lda, int rows, int kc, float* out) {
  PackTransposed(a, lda, rows, kc, kMr, kMr, out);
}

void PackBCols(const float* b, int ldb, int cols, int kc, float* out) {
  PackTransposed(b, ldb, cols < 16 ? cols : 16, kc, 16, kNr, out);
  PackTransposed(b + 16L * ldb, ldb, cols - 16, kc, 16, kNr, out + 16);
}

// ---------------------------------------------------------------------------------------------
// Narrow C (n <= 8, the output layers): a 32-wide micro-kernel would leave most lanes idle.

// out = alpha * acc + beta * c + bias for one element; beta == 0 never reads c.
inline void StoreScalar(float acc, float alpha, float beta, const float* bias, int j, float* c) {
  float v = alpha * acc;
  if (beta != 0.0f) v += beta * *c;
  if (bias != nullptr) v += bias[j];
  *c = v;
}

// Dot-product form, for op(A) rows contiguous: C(i, j) = dot(A row i, Bt row j), vectorised over
// k, two rows of C at a time (2 * NJ <= 16 accumulators), one horizontal sum per element at the
// end (a fixed reduction tree, so the result depends on nothing but the inputs).
template <int NJ>
void SmallNDotRows(int rows, int k, float alpha, const float* a, int lda, const float* bt, int ldbt,
                   float beta, float* c, int ldc, const float* bias) {
  int i = 0;
  for (; i + 2 <= rows; i += 2) {
    const float* a0 = a + static_cast<long>(i) * lda;
    const float* a1 = a0 + lda;
    __m512 acc0[NJ], acc1[NJ];
    for (int j = 0; j < NJ; ++j) acc0[j] = acc1[j] = _mm512_setzero_ps();
    for (int p = 0; p < k; p += 16) {
      const __mmask16 mask = LaneMask(k - p);
      const __m512 x0 = _mm512_maskz_loadu_ps(mask, a0 + p);
      const __m512 x1 = _mm512_maskz_loadu_ps(mask, a1 + p);
      // A streams from memory at 2 rows per ~8 k-chunks of FMAs; fetching the next row pair now
      // measured 5x faster at 13056 x 8 x 512 than leaving it to the hardware prefetcher.
      _mm_prefetch(reinterpret_cast<const char*>(a0 + 2L * lda + p), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(a1 + 2L * lda + p), _MM_HINT_T0);
#pragma GCC unroll 8
      for (int j = 0; j < NJ; ++j) {
        const __m512 w = _mm512_maskz_loadu_ps(mask, bt + static_cast<long>(j) * ldbt + p);
        acc0[j] = _mm512_fmadd_ps(x0, w, acc0[j]);
        acc1[j] = _mm512_fmadd_ps(x1, w, acc1[j]);
      }
    }
    float* c0 = c + static_cast<long>(i) * ldc;
    for (int j = 0; j < NJ; ++j) {
      StoreScalar(_mm512_reduce_add_ps(acc0[j]), alpha, beta, bias, j, c0 + j);
      StoreScalar(_mm512_reduce_add_ps(acc1[j]), alpha, beta, bias, j, c0 + ldc + j);
    }
  }
  if (i < rows) {
    const float* a0 = a + static_cast<long>(i) * lda;
    __m512 acc0[NJ];
    for (int j = 0; j < NJ; ++j) acc0[j] = _mm512_setzero_ps();
    for (int p = 0; p < k; p += 16) {
      const __mmask16 mask = LaneMask(k - p);
      const __m512 x0 = _mm512_maskz_loadu_ps(mask, a0 + p);
#pragma GCC unroll 8
      for (int j = 0; j < NJ; ++j) {
        const __m512 w = _mm512_maskz_loadu_ps(mask, bt + static_cast<long>(j) * ldbt + p);
        acc0[j] = _mm512_fmadd_ps(x0, w, acc0[j]);
      }
    }
    float* c0 = c + static_cast<long>(i) * ldc;
    for (int j = 0; j < NJ; ++j) {
      StoreScalar(_mm512_reduce_add_ps(acc0[j]), alpha, beta, bias, j, c0 + j);
    }
  }
}

void SmallNDot(int rows, int n, int k, float alpha, const float* a, int lda, const float* bt,
               int ldbt, float beta, float* c, int ldc, const float* bias) {
  using Fn = void (*)(int, int, float, const float*, int, const float*, int, float, float*, int,
                      const float*);
  static constexpr Fn kTable[] = {nullptr,           &SmallNDotRows<1>, &SmallNDotRows<2>,
                                  &SmallNDotRows<3>, &SmallNDotRows<4>, &SmallNDotRows<5>,
                                  &SmallNDotRows<6>, &SmallNDotRows<7>, &SmallNDotRows<8>};
  kTable[n](rows, k, alpha, a, lda, bt, ldbt, beta, c, ldc, bias);
}

// Outer-product form, for op(A) = A^T (A stored k x m, so a row of the stored A holds consecutive
// rows of C): vectorised over the rows of C, 32 at a time, NJ <= 8 columns, 2 * NJ accumulators,
// op(B)(p, j) broadcast from b[p * b_row_stride + j * b_col_stride]. Each C element is one
// sequential sum over p, the same as the packed kernel's order.
constexpr long kOuterPrefetchRows = 16;  // rows ahead; 4-32 measured, 16 best on 2 threads

template <int NJ>
void SmallNOuterCols(int rows, int k, float alpha, const float* a, int lda, const float* b,
                     int b_row_stride, int b_col_stride, float beta, float* c, int ldc,
                     const float* bias) {
  for (int i0 = 0; i0 < rows; i0 += 32) {
    const __mmask16 m0 = LaneMask(rows - i0), m1 = LaneMask(rows - i0 - 16);
    __m512 acc0[NJ], acc1[NJ];
    for (int j = 0; j < NJ; ++j) acc0[j] = acc1[j] = _mm512_setzero_ps();
    const float* ap = a + i0;
    const float* bp = b;
    for (int p = 0; p < k; ++p) {
      const __m512 x0 = _mm512_maskz_loadu_ps(m0, ap);
      const __m512 x1 = _mm512_maskz_loadu_ps(m1, ap + 16);
      // Two lines per 2 KiB row is a stride the hardware prefetcher follows poorly.
      _mm_prefetch(reinterpret_cast<const char*>(ap + kOuterPrefetchRows * lda), _MM_HINT_T0);
      _mm_prefetch(reinterpret_cast<const char*>(ap + kOuterPrefetchRows * lda + 16), _MM_HINT_T0);
#pragma GCC unroll 8
      for (int j = 0; j < NJ; ++j) {
        const __m512 w = _mm512_set1_ps(bp[static_cast<long>(j) * b_col_stride]);
        acc0[j] = _mm512_fmadd_ps(x0, w, acc0[j]);
        acc1[j] = _mm512_fmadd_ps(x1, w, acc1[j]);
      }
      ap += lda;
      bp += b_row_stride;
    }
    alignas(64) float tile[NJ][32];
    for (int j = 0; j < NJ; ++j) {
      _mm512_store_ps(tile[j], acc0[j]);
      _mm512_store_ps(tile[j] + 16, acc1[j]);
    }
    const int height = rows - i0 < 32 ? rows - i0 : 32;
    for (int r = 0; r < height; ++r) {
      float* cr = c + static_cast<long>(i0 + r) * ldc;
      for (int j = 0; j < NJ; ++j) StoreScalar(tile[j][r], alpha, beta, bias, j, cr + j);
    }
  }
}

void SmallNOuter(int rows, int n, int k, float alpha, const float* a, int lda, const float* b,
                 int b_row_stride, int b_col_stride, float beta, float* c, int ldc,
                 const float* bias) {
  using Fn = void (*)(int, int, float, const float*, int, const float*, int, int, float, float*,
                      int, const float*);
  static constexpr Fn kTable[] = {nullptr,
                                  &SmallNOuterCols<1>,
                                  &SmallNOuterCols<2>,
                                  &SmallNOuterCols<3>,
                                  &SmallNOuterCols<4>,
                                  &SmallNOuterCols<5>,
                                  &SmallNOuterCols<6>,
                                  &SmallNOuterCols<7>,
                                  &SmallNOuterCols<8>};
  kTable[n](rows, k, alpha, a, lda, b, b_row_stride, b_col_stride, beta, c, ldc, bias);
}

}  // namespace

const KernelSet& Avx512Kernels() {
  static const KernelSet kSet{
      "avx512 14x32", kMr,        kNr,        &Micro14x32,  &SmallM,
      &PackARows,     &PackBCols, &SmallNDot, &SmallNOuter, &MicroDirect14x32};
  return kSet;
}

}  // namespace dfc::nn::gemm_internal
