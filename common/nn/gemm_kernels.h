// Internal to Sgemm: the micro-kernel interface shared by gemm.cc (driver, packing, generic kernel)
// and gemm_avx512.cc (AVX-512 kernels), plus test hooks. Not part of the public nn API.
#pragma once

namespace dfc::nn::gemm_internal {

// Packed layouts (what the packing routines in gemm.cc write and the micro-kernels read):
//   A micro-panel: for each p in [0, kc), mr consecutive floats op(A)(i0 + r, p0 + p), r < mr,
//                  rows past the matrix edge zero-filled;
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
  PackARowsFn pack_a_rows;
  PackBColsFn pack_b_cols;
  SmallNDotFn small_n_dot;               // null: narrow C goes through the packed path
  SmallNOuterFn small_n_outer;           // null: likewise
  MicroDirectFn micro_direct = nullptr;  // null: A is always packed
};

// The AVX-512 set (gemm_avx512.cc; needs avx512f/dq/bw/vl at run time) and the portable one.
const KernelSet& Avx512Kernels();
const KernelSet& GenericKernels();

// Test hook: when true, Sgemm uses GenericKernels() even on an AVX-512 CPU. Not thread-safe with
// concurrent Sgemm calls; set it between calls. Packed forms (SgemmPackB, and the workspaces that
// hold them) depend on the active kernels: make them after setting it.
void ForceGenericKernels(bool force);

// Tuning hook (benchmarks): overrides the cache blocking, KC (k block), MC (rows of A per packed
// block) and NC (columns of B per packed panel); values <= 0 keep the current setting. Call between
// Sgemm calls only.
void SetBlocking(int kc, int mc, int nc);

}  // namespace dfc::nn::gemm_internal
