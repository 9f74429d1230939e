// Internal to Sgemm: the micro-kernel interface shared by gemm.cc (driver, packing) and the kernel
// sets' files (gemm_avx512.cc, gemm_avx2.cc, gemm_portable.cc, written once in gemm_simd.h), plus
// tuning hooks. Not part of the public nn API.
#pragma once

#include "common/nn/isa.h"

namespace dfc::nn::gemm_internal {

// Packed layouts (what the packing routines in gemm.cc write and the micro-kernels read):
//   A micro-panel: for each p in [0, kc), mr consecutive floats op(A)(i0 + r, p0 + p), r < mr,
//                  rows past the matrix edge zero-filled (each a_copies times, KernelSet);
//   B micro-panel: for each p in [0, kc), nr consecutive floats op(B)(p0 + p, j0 + j), j < nr,
//                  columns past the matrix edge zero-filled.
// The micro-kernel computes the rows x cols tile (rows <= mr, cols <= nr)
//   C = alpha * A_panel * B_panel + beta * C (+ bias[j])
// where beta == 0 never reads C and bias may be null. Columns >= cols are never touched.
using MicroKernelFn = void (*)(int kc, const float* a_panel, const float* b_panel, int rows,
                               int cols, float alpha, float beta, const float* bias, float* c,
                               int ldc);

// Few-row product with op(B) = B (row-major k x n, ldb): for each of the `rows` (1..4) rows i,
//   C(i, :) = alpha * sum_p op(A)(i, p) * B(p, :) + beta * C(i, :) (+ bias),
// where op(A)(i, p) = a[i * a_row_stride + p * a_col_stride]. Streams B row by row, unpacked:
// for m <= 4 packing B would cost more than the product itself.
using SmallMFn = void (*)(int rows, int n, int k, float alpha, const float* a, int a_row_stride,
                          int a_col_stride, const float* b, int ldb, float beta, float* c, int ldc,
                          const float* bias);

// Optional fast packing routines (null: the driver's portable ones).
// PackARowsFn: op(A) = A (not transposed); packs `rows` <= mr rows starting at a (row stride lda),
// kc columns, into one A micro-panel. PackBColsFn: op(B) = B^T (B stored n x k); packs `cols` <=
// nr rows of the stored B starting at b (row stride ldb), kc columns, into one B micro-panel.
using PackARowsFn = void (*)(const float* a, int lda, int rows, int kc, float* out);
using PackBColsFn = void (*)(const float* b, int ldb, int cols, int kc, float* out);

// Narrow C (n <= kSmallNMax). Dot form, for op(A) = A: rows x n block of C from A (rows x k,
// row stride lda) and Bt (n x k, row stride ldbt: op(B) transposed, so both operands run along k).
// Outer form, for op(A) = A^T: a points at A^T's column block (a[p * lda + i] = op(A)(i, p)) and
// op(B)(p, j) = b[p * b_row_stride + j * b_col_stride]. Same alpha / beta / bias contract as above.
constexpr int kSmallNMax = 8;
using SmallNDotFn = void (*)(int rows, int n, int k, float alpha, const float* a, int lda,
                             const float* bt, int ldbt, float beta, float* c, int ldc,
                             const float* bias);
using SmallNOuterFn = void (*)(int rows, int n, int k, float alpha, const float* a, int lda,
                               const float* b, int b_row_stride, int b_col_stride, float beta,
                               float* c, int ldc, const float* bias);

// The micro-kernel with A read in place: row r of the tile at a + r * lda (kc floats each), the
// same arithmetic as MicroKernelFn on the packed panel, so the same bits.
using MicroDirectFn = void (*)(int kc, const float* a, long lda, const float* b_panel, int rows,
                               int cols, float alpha, float beta, const float* bias, float* c,
                               int ldc);

struct KernelSet {
  const char* name;  // for SgemmKernelName(), e.g. "avx512 14x32"
  int mr;
  int nr;
  MicroKernelFn micro;
  SmallMFn small_m;
  PackARowsFn pack_a_rows;      // null: the driver's portable packing
  PackBColsFn pack_b_cols;      // likewise
  SmallNDotFn small_n_dot;      // null: narrow C goes through the packed path
  SmallNOuterFn small_n_outer;  // likewise
  MicroDirectFn micro_direct;   // null: A is always packed
  // Cache blocking of the driver's loop nest (gemm.cc): KC (k block: the KC x NR B micro-panel
  // stays in L1 while the A tiles stream past), MC (rows of A per packed block, a multiple of
  // mr: the MC x KC block stays in L2) and NC (columns of B per packed panel).
  int kc;
  int mc;
  int nc;
  // Micro-tiles per row block of the fused MLP paths (fused_blocks.h; even, for the Strassen
  // path's tile pairs): the block's activations stay in L2 while each layer's kernel streams past.
  int fused_panels;
  // Copies of each packed A value (1, or the vector lanes: the packed micro-kernel then loads a
  // whole vector instead of broadcasting one float; the portable set's SSE2 baseline has no
  // broadcast load, and its six broadcast shuffles per k step cost more than the wider panel).
  int a_copies = 1;
};

// The three sets (each file compiled for its ISA). Their tables are constexpr, so asking for one
// runs none of its ISA's code (gemm.cc keeps a copy of each); call its kernels only where
// CpuHasIsa says so.
const KernelSet& Avx512Kernels();
const KernelSet& Avx2Kernels();
const KernelSet& PortableKernels();
const KernelSet& KernelsFor(KernelIsa isa);
// KernelsFor(ActiveIsa()), with SetBlocking's overrides applied to kc, mc and nc.
const KernelSet& ActiveKernels();

// Tuning hook (benchmarks): overrides the active set's cache blocking, KC, MC and NC; values <= 0
// restore the set's own. Call between Sgemm calls only.
void SetBlocking(int kc, int mc, int nc);

}  // namespace dfc::nn::gemm_internal
