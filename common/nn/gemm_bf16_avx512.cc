// The avx512_bf16 kernel set's bf16 GEMM kernels (gemm_bf16_kernels.h): a 14 x 32 register-blocked
// vdpbf16ps micro-kernel on gemm_bf16.h's packed layout, and the vcvtne2ps2bf16 conversion.
// Compiled with the avx512 flags plus -mavx512bf16 (cmake/DfcHelpers.cmake's avx512_bf16 flavour)
// and -ffp-contract=off, so the epilogue's beta * C + bias is a multiply and two adds exactly as
// in the emulation (gemm_bf16_emulated.cc); called only where the active set is avx512_bf16.
//
// The tile: 14 rows x 32 columns = 28 zmm accumulators; per pair of k, B's two vectors (16
// columns x one pair each) are loaded once and each row's pair (one 32-bit word of A, read in
// place) is broadcast from memory into the instruction (vdpbf16ps zmm, zmm, m32bcst): 28
// independent chains cover the instruction's latency on both pipes. Each C element is one chain
// over the pairs in order, so the result does not depend on the tile or thread count.
//
// vdpbf16ps on Zen 5, measured (tests/common/nn/gemm_bf16_test.cc): per pair, acc + odd product
// first, then + even product, each rounded to float32 (round to nearest even); bf16 denormal
// inputs and a denormal accumulator read as zero, denormal results are flushed to zero.
// vcvtne(2)ps2bf16 rounds to nearest even, quiets NaNs and flushes float denormals to signed zero:
// FloatToBf16 (gemm_bf16.h) does the same.
#include <immintrin.h>

#include "common/nn/gemm_bf16_kernels.h"

namespace dfc::nn::gemm_internal {
namespace avx512_bf16 {
namespace {

constexpr int kMr = 14;

using Word = int __attribute__((may_alias, aligned(2)));  // one pair of bf16, read from A

// C tile (R x cols) of A * B_panel + beta * C (+ bias).
template <int R>
__attribute__((always_inline)) inline void Tile(int kp, const Bf16* a, long lda, const Bf16* b,
                                                int cols, float beta, const float* bias, float* c,
                                                int ldc) {
  __m512 acc[R][2];
#pragma GCC unroll 14
  for (int r = 0; r < R; ++r) acc[r][0] = acc[r][1] = _mm512_setzero_ps();
  for (int p = 0; p < kp; ++p) {
    const __m512bh b0 = (__m512bh)_mm512_load_si512(b + static_cast<long>(p) * 2 * kBf16Nr);
    const __m512bh b1 = (__m512bh)_mm512_load_si512(b + static_cast<long>(p) * 2 * kBf16Nr + 32);
#pragma GCC unroll 14
    for (int r = 0; r < R; ++r) {
      const __m512bh av = (__m512bh)_mm512_set1_epi32(
          *reinterpret_cast<const Word*>(a + r * lda + 2 * static_cast<long>(p)));
      acc[r][0] = _mm512_dpbf16_ps(acc[r][0], av, b0);
      acc[r][1] = _mm512_dpbf16_ps(acc[r][1], av, b1);
    }
  }
  const __mmask16 m0 = cols >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << cols) - 1);
  const __mmask16 m1 = cols >= 32   ? __mmask16(0xFFFF)
                       : cols <= 16 ? __mmask16(0)
                                    : __mmask16((1u << (cols - 16)) - 1);
  const __m512 vbeta = _mm512_set1_ps(beta);
  const __m512 bias0 = bias != nullptr ? _mm512_maskz_loadu_ps(m0, bias) : _mm512_setzero_ps();
  const __m512 bias1 = bias != nullptr ? _mm512_maskz_loadu_ps(m1, bias + 16) : _mm512_setzero_ps();
#pragma GCC unroll 14
  for (int r = 0; r < R; ++r) {
    float* cr = c + static_cast<long>(r) * ldc;
    __m512 v0 = acc[r][0], v1 = acc[r][1];
    if (beta != 0.0f) {
      v0 = _mm512_add_ps(v0, _mm512_mul_ps(vbeta, _mm512_maskz_loadu_ps(m0, cr)));
      v1 = _mm512_add_ps(v1, _mm512_mul_ps(vbeta, _mm512_maskz_loadu_ps(m1, cr + 16)));
    }
    if (bias != nullptr) {
      v0 = _mm512_add_ps(v0, bias0);
      v1 = _mm512_add_ps(v1, bias1);
    }
    _mm512_mask_storeu_ps(cr, m0, v0);
    _mm512_mask_storeu_ps(cr + 16, m1, v1);
  }
}

void Micro(int kp, const Bf16* a, long lda, const Bf16* b, int rows, int cols, float beta,
           const float* bias, float* c, int ldc) {
  switch (rows) {
#define DFC_BF16_TILE(R) \
  case R:                \
    return Tile<R>(kp, a, lda, b, cols, beta, bias, c, ldc);
    DFC_BF16_TILE(1)
    DFC_BF16_TILE(2)
    DFC_BF16_TILE(3)
    DFC_BF16_TILE(4)
    DFC_BF16_TILE(5)
    DFC_BF16_TILE(6)
    DFC_BF16_TILE(7)
    DFC_BF16_TILE(8)
    DFC_BF16_TILE(9)
    DFC_BF16_TILE(10)
    DFC_BF16_TILE(11)
    DFC_BF16_TILE(12)
    DFC_BF16_TILE(13)
    DFC_BF16_TILE(14)
#undef DFC_BF16_TILE
    default:
      return;
  }
}

void Convert(const float* x, std::size_t n, Bf16* out) {
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    // vcvtne2ps2bf16: the second operand fills the low 16 elements.
    const __m512bh v = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(x + i + 16), _mm512_loadu_ps(x + i));
    _mm512_storeu_si512(out + i, (__m512i)v);
  }
  for (; i < n; i += 16) {
    const std::size_t left = n - i;
    const __mmask16 m = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1);
    const __m256bh v = _mm512_cvtneps_pbh(_mm512_maskz_loadu_ps(m, x + i));
    _mm256_mask_storeu_epi16(out + i, m, (__m256i)v);
  }
}

}  // namespace
}  // namespace avx512_bf16

const Bf16KernelSet& Avx512Bf16Kernels() {
  static constexpr Bf16KernelSet kSet{.name = "avx512_bf16 14x32 vdpbf16ps",
                                      .mr = avx512_bf16::kMr,
                                      .micro = &avx512_bf16::Micro,
                                      .convert = &avx512_bf16::Convert};
  return kSet;
}

}  // namespace dfc::nn::gemm_internal
