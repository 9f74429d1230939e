// The bf16 GEMM: bfloat16 inputs, float32 products, float32 accumulation and outputs, for the
// gradient-free passes that matmul_precision.h's kBf16Inference selects. On a CPU with AVX-512
// BF16 each vdpbf16ps does 32 multiply-adds (pairs of k), twice the float FMA's 16.
//
// bf16 is the upper half of a float32 (1 sign, 8 exponent, 7 mantissa bits: 8 significant bits),
// rounded to nearest even: relative error at most u = 2^-8 per input. A product of two rounded
// inputs is exact in float32 (16 significant bits), so the error of C(i, j) against the exact
// product of the unrounded inputs is at most
//   (2u + u^2 + gamma_k) sum_p |A(i, p)| |B(p, j)|,   gamma_k = k 2^-24 / (1 - k 2^-24)
// (the inputs' rounding, then float32 accumulation over k terms): ~0.8 % of the absolute sum.
//
// Packed B: op(B) (k x n) in panels of kBf16Nr = 32 columns; panel q at q * (kp * 64) elements,
// kp = ceil(k / 2) pairs; inside it, pair p's 32 columns as [B(2p, j), B(2p + 1, j)] for j in
// the panel (the layout one vdpbf16ps reads: 16 columns x one pair per 512-bit register).
// Columns past n and the odd row past k are zero. A (for the packed serial call) is row-major
// bf16, k even, lda even, read in place: row i's pair p is the 32-bit word at a + i * lda + 2p.
//
// Every C element is one sequential chain over the pairs p, whatever the tile or thread count,
// so results are bitwise identical for 1 and 2 threads. No allocation in steady state (per-thread
// buffers grow once).
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/nn/gemm.h"

namespace dfc::nn {

using Bf16 = std::uint16_t;  // a bfloat16, stored as its bits

// Round to nearest even; NaN stays NaN (quiet), infinities stay infinite, float denormals become
// zero of their sign (what vcvtneps2bf16 does: the native FloatsToBf16 is bitwise this).
inline Bf16 FloatToBf16(float x) {
  std::uint32_t u;
  __builtin_memcpy(&u, &x, 4);
  if ((u & 0x7FFFFFFFu) > 0x7F800000u) return static_cast<Bf16>((u >> 16) | 0x0040u);
  if ((u & 0x7F800000u) == 0) return static_cast<Bf16>((u >> 16) & 0x8000u);
  u += 0x7FFFu + ((u >> 16) & 1u);
  return static_cast<Bf16>(u >> 16);
}
inline float Bf16ToFloat(Bf16 h) {
  const std::uint32_t u = static_cast<std::uint32_t>(h) << 16;
  float x;
  __builtin_memcpy(&x, &u, 4);
  return x;
}
// x rounded to the nearest bf16, as a float.
inline float RoundBf16(float x) { return Bf16ToFloat(FloatToBf16(x)); }
// out[i] = FloatToBf16(x[i]) for i < n (vectorised on the active set).
void FloatsToBf16(const float* x, std::size_t n, Bf16* out);

inline constexpr int kBf16Nr = 32;

// Bf16 elements the packed op(B) (k x n) needs: a multiple of 32 (64 bytes), so forms laid end to
// end in one buffer keep their alignment; `packed` must be 64-byte aligned.
std::size_t Bf16PackedBSize(int k, int n);
// Packs op(B) = B (tb kNo, stored k x n) or B^T (kYes, stored n x k), each row p of op(B) first
// multiplied by row_scale[p] when row_scale is not null (diag(scale) B: IntegrateEuler's LayerNorm
// fold), then rounded to bf16.
void Bf16PackB(Trans tb, int k, int n, const float* b, int ldb, const float* row_scale,
               Bf16* packed);
// The column sums of the packed (scaled, rounded) op(B): colsum[j] = sum_p bf16(B(p, j)), in
// float, p in order. The LayerNorm fold's c1 must be the sum of the kernel the GEMM really uses.
void Bf16PackedColumnSums(int k, int n, const Bf16* packed, float* colsum);
// C[m x n] = A[m x k] * B + beta * C (+ bias), A row-major bf16 (k even, lda even), B packed; on
// the calling thread only. beta == 0 never reads C.
void Bf16GemmPackedSerial(int m, int n, int k, const Bf16* a, int lda, const Bf16* packed,
                          float beta, float* c, int ldc, const float* bias = nullptr);
// Sgemm's contract (gemm.h) with op(A) and op(B) rounded to bf16 first: any transposes, sizes
// and strides, OpenMP over row blocks of C. For tests and benchmarks (the fused paths call the
// packed form); allocates only on the first call of a size.
void SgemmBf16(Trans ta, Trans tb, int m, int n, int k, float alpha, const float* a, int lda,
               const float* b, int ldb, float beta, float* c, int ldc, const float* bias = nullptr);

// The micro-kernel in use, e.g. "avx512_bf16 14x32 vdpbf16ps" or "emulated 4x32".
std::string Bf16KernelName();
// The packed kernel's row unit (its micro-tile height): row blocks that are multiples of it waste
// no lanes.
int Bf16RowUnit();

}  // namespace dfc::nn
