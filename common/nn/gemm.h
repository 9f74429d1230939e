// General matrix multiply on row-major matrices: the one kernel every layer's forward and backward
// pass is made of.
//
//   C[m x n] = alpha * op(A)[m x k] * op(B)[k x n] + beta * C  (+ bias[n] added to every row)
//
// All matrices are row-major. op(A) = A when ta == Trans::kNo (A stored m x k, lda >= k) and A^T
// when ta == Trans::kYes (A stored k x m, lda >= m); likewise op(B) with ldb. beta == 0 never reads
// C, so C may hold garbage (NaN included). bias may be null.
//
// The float path (Sgemm) is the fast one: packed panels and a register-blocked micro-kernel of the
// active kernel set (isa.h: avx512, avx2 or portable, chosen at run time), multi-threaded
// with OpenMP over row and column blocks of C, never over k, so every element of C is summed in the
// same order whatever the thread count: results are bitwise identical for 1 and 2 threads. Called
// from inside an OpenMP parallel region it runs on the calling thread only. Packing buffers are
// allocated once per thread on first use and reused: no heap allocation in steady state.
//
// The double path (Gemm<double>) is the straightforward reference the finite-difference gradient
// checks run on; it is not meant to be fast.
#pragma once

#include <string>
#include <type_traits>

namespace dfc::nn {

enum class Trans { kNo, kYes };

// Fast float GEMM (see above).
void Sgemm(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
           const float* b, int ldb, float beta, float* c, int ldc, const float* bias = nullptr);

// Naive triple loop with the same contract, for any scalar type: the reference the fast kernel is
// tested against, and the double-precision path. Accumulates in T.
template <typename T>
void GemmReference(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda,
                   const T* b, int ldb, T beta, T* c, int ldc, const T* bias = nullptr);

// The layers' entry point: Sgemm for float, GemmReference for double.
template <typename T>
inline void Gemm(Trans ta, Trans tb, int m, int n, int k, T alpha, const T* a, int lda, const T* b,
                 int ldb, T beta, T* c, int ldc, const T* bias = nullptr) {
  if constexpr (std::is_same_v<T, float>) {
    Sgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, bias);
  } else {
    GemmReference(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc, bias);
  }
}

// Pre-packed op(B), for many products with one B: a layer's kernel streamed past the row blocks of
// one inference call (Mlp<float>::Infer). The packed form is exactly what Sgemm builds internally,
// so SgemmPackedSerial(m, A, packed) is bitwise equal to Sgemm(m, A, B) for every m > 4 (Sgemm's
// few-row kernel, m <= 4, sums in another order), and independent of how the rows are split.
//
// SgemmPackedBSize: floats the packed form of a k x n op(B) needs (a multiple of 16, so forms laid
// end to end in one buffer keep its alignment); `packed` must be 64-byte aligned. SgemmPackB packs
// the share `part` of `parts` of it (parts threads may pack one B together, each its own share).
// SgemmPackedSerial: C[m x n] = op(A)[m x k] * B + beta * C (+ bias), op(A) = A (lda >= k), on the
// calling thread only; allocates nothing once the thread's packing buffer exists. The kernels read
// A in place, row by row (no A packing: the callers' row blocks sit in L2).
std::size_t SgemmPackedBSize(int k, int n);
void SgemmPackB(Trans tb, int k, int n, const float* b, int ldb, float* packed, int part = 0,
                int parts = 1);
void SgemmPackedSerial(int m, int n, int k, const float* a, int lda, const float* packed,
                       float beta, float* c, int ldc, const float* bias = nullptr);
// Multiplies row p of the packed op(B) (k x n) by scale[p], in place: diag(scale) B without
// repacking (IntegrateEuler folds a LayerNorm scale into the next layer's kernel this way).
void SgemmScalePackedRows(int k, int n, const float* scale, float* packed);
// Allocates the calling thread's packing buffer for SgemmPackedSerial now, if it has none: called
// by every thread of a parallel region before its work is shared out, so that a thread which got
// no work on the first call does not allocate on a later one.
void SgemmReserveSerial();
// The packed kernel's row unit (its micro-tile height, e.g. 14): row blocks that are multiples of
// it waste no lanes.
int SgemmRowUnit();
// Micro-tiles per row block of the fused MLP paths on the active set (even): SgemmRowUnit() times
// this is a block's rows, sized so the block's activations stay in that set's target L2.
int SgemmBlockPanels();

// Which float micro-kernel Sgemm uses, e.g. "avx512 14x32", "avx2 6x16" or "portable 5x8", for
// benchmark reports.
std::string SgemmKernelName();

}  // namespace dfc::nn
