// Sgemm's micro-kernels written once over a vector type V (simd_avx512.h, simd_avx2.h,
// simd_portable.h) and instantiated in one file per kernel set (gemm_avx512.cc, gemm_avx2.cc,
// gemm_portable.cc), each compiled for its ISA. Internal to Sgemm; the contracts are those of
// gemm_kernels.h. Everything here is a template on V, so no two ISAs' code ever shares a symbol.
//
// The packed micro-kernel is MR rows x NV vectors: MR * NV accumulators, NV registers for the B
// row, A broadcast from memory into the FMAs (vfmadd231ps with a broadcast operand where the ISA
// has one). Each element of C is one sequential chain of FMAs over p, whatever the tile it falls
// in, so every path (packed or direct A, full or edge tile) gives the same bits.
#pragma once

#include <utility>

#include "common/nn/gemm_kernels.h"

namespace dfc::nn::gemm_internal::simd_kernels {

// out = alpha * acc + beta * c + bias over `count` lanes (all of them when count >= kLanes: plain
// loads and stores, which AVX2's masked ones are slower than); beta == 0 never loads c.
template <class V>
inline void StoreLanes(typename V::Reg acc, int count, typename V::Reg alpha, float beta,
                       const float* bias, float* c) {
  using Reg = typename V::Reg;
  Reg v = V::Mul(alpha, acc);
  if (count >= V::kLanes) {
    if (beta != 0.0f) v = V::Fmadd(V::Set1(beta), V::LoadU(c), v);
    if (bias != nullptr) v = V::Add(v, V::LoadU(bias));
    V::StoreU(c, v);
    return;
  }
  const typename V::Mask mask = V::First(count);
  if (beta != 0.0f) v = V::Fmadd(V::Set1(beta), V::LoadMasked(mask, c), v);
  if (bias != nullptr) v = V::Add(v, V::LoadMasked(mask, bias));
  V::StoreMasked(c, mask, v);
}

// R <= MR rows of the MR x (NV kLanes) tile. kDirect: A read in place, row r at a + r * lda
// (SgemmPackedSerial's row blocks, already in L2: two base pointers keep the addressing in
// registers); else a packed micro-panel of stride MR, each value kCopies times (kCopies ==
// kLanes: a vector load instead of a broadcast; KernelSet::a_copies).
template <class V, int MR, int NV, int R, bool kDirect, int kCopies = 1>
void MicroT(int kc, const float* a, long lda, const float* b, int cols, float alpha, float beta,
            const float* bias, float* c, int ldc) {
  using Reg = typename V::Reg;
  constexpr int kNr = NV * V::kLanes;
  constexpr int kHalf = (MR + 1) / 2;
  Reg acc[NV][R];
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    // C is touched only at the end; fetching its lines now hides the miss behind the k loop.
#pragma GCC unroll 4
    for (int v = 0; v < NV; v += (64 / 4 + V::kLanes - 1) / V::kLanes) {
      __builtin_prefetch(c + static_cast<long>(r) * ldc + v * V::kLanes, 1, 3);
    }
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc[v][r] = V::Zero();
  }
  const float* a_half = a + kHalf * lda;  // kDirect: the second base
  for (int p = 0; p < kc; ++p) {
    Reg bv[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) bv[v] = V::Load(b + v * V::kLanes);
#pragma GCC unroll 16
    for (int r = 0; r < R; ++r) {
      Reg av;
      if constexpr (kDirect) {
        av = V::Set1((r < kHalf ? a + r * lda : a_half + (r - kHalf) * lda)[p]);
      } else if constexpr (kCopies == V::kLanes) {
        av = V::Load(a + r * V::kLanes);
      } else {
        static_assert(kCopies == 1, "A values packed once or once per lane");
        av = V::Set1(a[r]);
      }
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[v][r] = V::Fmadd(av, bv[v], acc[v][r]);
    }
    if constexpr (!kDirect) a += MR * kCopies;
    b += kNr;
  }
  const Reg valpha = V::Set1(alpha);
#pragma GCC unroll 16
  for (int r = 0; r < R; ++r) {
    float* cr = c + static_cast<long>(r) * ldc;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      const int count = cols - v * V::kLanes;
      if (count <= 0) break;
      StoreLanes<V>(acc[v][r], count, valpha, beta,
                    bias != nullptr ? bias + v * V::kLanes : nullptr, cr + v * V::kLanes);
    }
  }
}

template <class V, int MR, int NV, int R, int kCopies>
void MicroPacked(int kc, const float* a, const float* b, int cols, float alpha, float beta,
                 const float* bias, float* c, int ldc) {
  MicroT<V, MR, NV, R, false, kCopies>(kc, a, 0, b, cols, alpha, beta, bias, c, ldc);
}

template <class V, int MR, int NV, int R>
void MicroDirectRows(int kc, const float* a, long lda, const float* b, int cols, float alpha,
                     float beta, const float* bias, float* c, int ldc) {
  MicroT<V, MR, NV, R, true>(kc, a, lda, b, cols, alpha, beta, bias, c, ldc);
}

// Function tables by tile height (index R, 1..MR), as static members of a class template (not
// std::array, whose member functions all ISAs would instantiate under one symbol).
template <class V, int MR, int NV, int kCopies, class Seq>
struct MicroTables;
template <class V, int MR, int NV, int kCopies, int... R>
struct MicroTables<V, MR, NV, kCopies, std::integer_sequence<int, R...>> {
  using PackedFn = void (*)(int, const float*, const float*, int, float, float, const float*,
                            float*, int);
  using DirectFn = void (*)(int, const float*, long, const float*, int, float, float, const float*,
                            float*, int);
  static constexpr PackedFn kPacked[] = {nullptr, &MicroPacked<V, MR, NV, R + 1, kCopies>...};
  static constexpr DirectFn kDirect[] = {nullptr, &MicroDirectRows<V, MR, NV, R + 1>...};
};
template <class V, int MR, int NV, int kCopies = 1>
using MicroTablesFor = MicroTables<V, MR, NV, kCopies, std::make_integer_sequence<int, MR>>;

template <class V, int MR, int NV, int kCopies = 1>
void Micro(int kc, const float* a, const float* b, int rows, int cols, float alpha, float beta,
           const float* bias, float* c, int ldc) {
  if (rows == MR) {
    MicroPacked<V, MR, NV, MR, kCopies>(kc, a, b, cols, alpha, beta, bias, c, ldc);
  } else {
    MicroTablesFor<V, MR, NV, kCopies>::kPacked[rows](kc, a, b, cols, alpha, beta, bias, c, ldc);
  }
}

template <class V, int MR, int NV>
void MicroDirect(int kc, const float* a, long lda, const float* b, int rows, int cols, float alpha,
                 float beta, const float* bias, float* c, int ldc) {
  if (rows == MR) {
    MicroDirectRows<V, MR, NV, MR>(kc, a, lda, b, cols, alpha, beta, bias, c, ldc);
  } else {
    MicroTablesFor<V, MR, NV>::kDirect[rows](kc, a, lda, b, cols, alpha, beta, bias, c, ldc);
  }
}

// Few-row direct kernel: R rows of C, NV vectors per column block, R * NV accumulators. B is read
// straight from its rows; the last block masks its lanes.
template <class V, int R, int NV>
void SmallMBlock(int n, int k, float alpha, const float* a, int a_row_stride, int a_col_stride,
                 const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  using Reg = typename V::Reg;
  constexpr int kBlock = NV * V::kLanes;
  const Reg valpha = V::Set1(alpha);
  for (int j0 = 0; j0 < n; j0 += kBlock) {
    Reg acc[R][NV];
#pragma GCC unroll 16
    for (int v = 0; v < NV; ++v) {
#pragma GCC unroll 4
      for (int r = 0; r < R; ++r) acc[r][v] = V::Zero();
    }
    const float* bp = b + j0;
    const float* ap = a;
    auto k_loop = [&](auto load_b) {
      for (int p = 0; p < k; ++p) {
        Reg bv[NV];
#pragma GCC unroll 16
        for (int v = 0; v < NV; ++v) bv[v] = load_b(v, bp + v * V::kLanes);
#pragma GCC unroll 4
        for (int r = 0; r < R; ++r) {
          const Reg av = V::Set1(ap[static_cast<long>(r) * a_row_stride]);
#pragma GCC unroll 16
          for (int v = 0; v < NV; ++v) acc[r][v] = V::Fmadd(av, bv[v], acc[r][v]);
        }
        bp += ldb;
        ap += a_col_stride;
      }
    };
    if (j0 + kBlock <= n) {
      k_loop([](int, const float* p) { return V::LoadU(p); });
    } else {
      typename V::Mask mask[NV];
      for (int v = 0; v < NV; ++v) mask[v] = V::First(n - j0 - v * V::kLanes);
      k_loop([&](int v, const float* p) { return V::LoadMasked(mask[v], p); });
    }
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 16
      for (int v = 0; v < NV; ++v) {
        const int j = j0 + v * V::kLanes;
        if (j >= n) break;
        StoreLanes<V>(acc[r][v], n - j, valpha, beta, bias != nullptr ? bias + j : nullptr,
                      c + static_cast<long>(r) * ldc + j);
      }
    }
  }
}

// Accumulators per block: 16 of 32 registers (AVX-512), 12 of 16 (AVX2, SSE2, NEON).
template <class V>
void SmallM(int rows, int n, int k, float alpha, const float* a, int a_row_stride, int a_col_stride,
            const float* b, int ldb, float beta, float* c, int ldc, const float* bias) {
  constexpr bool kWide = V::kRegisters >= 32;
  switch (rows) {
    case 1:
      return SmallMBlock < V, 1,
             kWide ? 16
                   : 8 > (n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
    case 2:
      return SmallMBlock < V, 2,
             kWide ? 8
                   : 6 > (n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
    case 3:
      return SmallMBlock<V, 3, 4>(n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc,
                                  bias);
    default:
      return SmallMBlock < V, 4,
             kWide ? 4
                   : 3 > (n, k, alpha, a, a_row_stride, a_col_stride, b, ldb, beta, c, ldc, bias);
  }
}

// out = alpha * acc + beta * c + bias for one element; beta == 0 never reads c. (A template on V,
// like everything here, so that each ISA's copy has a symbol of its own.)
template <class V>
inline void StoreScalar(float acc, float alpha, float beta, const float* bias, int j, float* c) {
  float v = alpha * acc;
  if (beta != 0.0f) v += beta * *c;
  if (bias != nullptr) v += bias[j];
  *c = v;
}

// Narrow C, dot form (op(A) rows contiguous): C(i, j) = dot(A row i, Bt row j), vectorised over
// k, two rows of C at a time, one horizontal sum per element at the end (a fixed reduction tree,
// so the result depends on nothing but the inputs).
template <class V, int NJ>
void SmallNDotRows(int rows, int k, float alpha, const float* a, int lda, const float* bt, int ldbt,
                   float beta, float* c, int ldc, const float* bias) {
  using Reg = typename V::Reg;
  constexpr int L = V::kLanes;
  auto load = [](int left, const float* p) {
    return left >= L ? V::LoadU(p) : V::LoadMasked(V::First(left), p);
  };
  int i = 0;
  for (; i + 2 <= rows; i += 2) {
    const float* a0 = a + static_cast<long>(i) * lda;
    const float* a1 = a0 + lda;
    Reg acc0[NJ], acc1[NJ];
    for (int j = 0; j < NJ; ++j) acc0[j] = acc1[j] = V::Zero();
    for (int p = 0; p < k; p += L) {
      const Reg x0 = load(k - p, a0 + p);
      const Reg x1 = load(k - p, a1 + p);
      // A streams from memory at 2 rows per ~8 k-chunks of FMAs; fetching the next row pair now
      // measured 5x faster at 13056 x 8 x 512 (AVX-512) than leaving it to the hardware prefetcher.
      if (p % 16 == 0) {
        __builtin_prefetch(a0 + 2L * lda + p, 0, 3);
        __builtin_prefetch(a1 + 2L * lda + p, 0, 3);
      }
#pragma GCC unroll 8
      for (int j = 0; j < NJ; ++j) {
        const Reg w = load(k - p, bt + static_cast<long>(j) * ldbt + p);
        acc0[j] = V::Fmadd(x0, w, acc0[j]);
        acc1[j] = V::Fmadd(x1, w, acc1[j]);
      }
    }
    float* c0 = c + static_cast<long>(i) * ldc;
    for (int j = 0; j < NJ; ++j) {
      StoreScalar<V>(V::ReduceAdd(acc0[j]), alpha, beta, bias, j, c0 + j);
      StoreScalar<V>(V::ReduceAdd(acc1[j]), alpha, beta, bias, j, c0 + ldc + j);
    }
  }
  if (i < rows) {
    const float* a0 = a + static_cast<long>(i) * lda;
    Reg acc0[NJ];
    for (int j = 0; j < NJ; ++j) acc0[j] = V::Zero();
    for (int p = 0; p < k; p += L) {
      const Reg x0 = load(k - p, a0 + p);
#pragma GCC unroll 8
      for (int j = 0; j < NJ; ++j) {
        acc0[j] = V::Fmadd(x0, load(k - p, bt + static_cast<long>(j) * ldbt + p), acc0[j]);
      }
    }
    float* c0 = c + static_cast<long>(i) * ldc;
    for (int j = 0; j < NJ; ++j) {
      StoreScalar<V>(V::ReduceAdd(acc0[j]), alpha, beta, bias, j, c0 + j);
    }
  }
}

template <class V, class Seq>
struct DotTables;
template <class V, int... J>
struct DotTables<V, std::integer_sequence<int, J...>> {
  using Fn = void (*)(int, int, float, const float*, int, const float*, int, float, float*, int,
                      const float*);
  static constexpr Fn kFns[] = {nullptr, &SmallNDotRows<V, J + 1>...};
};

template <class V>
void SmallNDot(int rows, int n, int k, float alpha, const float* a, int lda, const float* bt,
               int ldbt, float beta, float* c, int ldc, const float* bias) {
  DotTables<V, std::make_integer_sequence<int, kSmallNMax>>::kFns[n](rows, k, alpha, a, lda, bt,
                                                                     ldbt, beta, c, ldc, bias);
}

// Narrow C, outer-product form (op(A) = A^T, A stored k x m, so a row of the stored A holds
// consecutive rows of C): vectorised over the rows of C, two vectors at a time, NJ <= 8 columns,
// op(B)(p, j) broadcast from b[p * b_row_stride + j * b_col_stride]. Each C element is one
// sequential sum over p, the packed kernel's order.
constexpr long kOuterPrefetchRows = 16;  // rows ahead; 4-32 measured, 16 best on 2 threads

template <class V, int NJ>
void SmallNOuterCols(int rows, int k, float alpha, const float* a, int lda, const float* b,
                     int b_row_stride, int b_col_stride, float beta, float* c, int ldc,
                     const float* bias) {
  using Reg = typename V::Reg;
  constexpr int L = V::kLanes;
  for (int i0 = 0; i0 < rows; i0 += 2 * L) {
    const typename V::Mask m0 = V::First(rows - i0), m1 = V::First(rows - i0 - L);
    const bool full = rows - i0 >= 2 * L;
    Reg acc0[NJ], acc1[NJ];
    for (int j = 0; j < NJ; ++j) acc0[j] = acc1[j] = V::Zero();
    const float* ap = a + i0;
    const float* bp = b;
    for (int p = 0; p < k; ++p) {
      const Reg x0 = full ? V::LoadU(ap) : V::LoadMasked(m0, ap);
      const Reg x1 = full ? V::LoadU(ap + L) : V::LoadMasked(m1, ap + L);
      // Two vectors per 2 KiB row is a stride the hardware prefetcher follows poorly.
      __builtin_prefetch(ap + kOuterPrefetchRows * lda, 0, 3);
      if constexpr (2 * L * 4 > 64) __builtin_prefetch(ap + kOuterPrefetchRows * lda + 16, 0, 3);
#pragma GCC unroll 8
      for (int j = 0; j < NJ; ++j) {
        const Reg w = V::Set1(bp[static_cast<long>(j) * b_col_stride]);
        acc0[j] = V::Fmadd(x0, w, acc0[j]);
        acc1[j] = V::Fmadd(x1, w, acc1[j]);
      }
      ap += lda;
      bp += b_row_stride;
    }
    alignas(64) float tile[NJ][2 * L];
    for (int j = 0; j < NJ; ++j) {
      V::Store(tile[j], acc0[j]);
      V::Store(tile[j] + L, acc1[j]);
    }
    const int height = rows - i0 < 2 * L ? rows - i0 : 2 * L;
    for (int r = 0; r < height; ++r) {
      float* cr = c + static_cast<long>(i0 + r) * ldc;
      for (int j = 0; j < NJ; ++j) StoreScalar<V>(tile[j][r], alpha, beta, bias, j, cr + j);
    }
  }
}

template <class V, class Seq>
struct OuterTables;
template <class V, int... J>
struct OuterTables<V, std::integer_sequence<int, J...>> {
  using Fn = void (*)(int, int, float, const float*, int, const float*, int, int, float, float*,
                      int, const float*);
  static constexpr Fn kFns[] = {nullptr, &SmallNOuterCols<V, J + 1>...};
};

template <class V>
void SmallNOuter(int rows, int n, int k, float alpha, const float* a, int lda, const float* b,
                 int b_row_stride, int b_col_stride, float beta, float* c, int ldc,
                 const float* bias) {
  OuterTables<V, std::make_integer_sequence<int, kSmallNMax>>::kFns[n](
      rows, k, alpha, a, lda, b, b_row_stride, b_col_stride, beta, c, ldc, bias);
}

}  // namespace dfc::nn::gemm_internal::simd_kernels
