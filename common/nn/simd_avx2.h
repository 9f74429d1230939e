// simd::Avx2: the vector type of the AVX2 + FMA3 instantiations of the nn core's SIMD templates
// (gemm_simd.h, gelu_tail_simd.h). Include it only from files compiled with -mavx2 -mfma
// (common/CMakeLists.txt). AVX2 has no mask registers: a mask is a vector of lanes set to all ones,
// and the masked loads and stores (vmaskmovps) never touch the lanes it leaves out, so a ragged
// row end never faults. Stateless.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace dfc::nn::simd {

struct Avx2 {
  using Reg = __m256;
  using Mask = __m256i;
  static constexpr int kLanes = 8;
  static constexpr int kRegisters = 16;

  static Mask First(int count) {  // lanes [0, count)
    return _mm256_cmpgt_epi32(_mm256_set1_epi32(count), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  }
  static Reg Zero() { return _mm256_setzero_ps(); }
  static Reg Set1(float x) { return _mm256_set1_ps(x); }
  static Reg Load(const float* p) { return _mm256_load_ps(p); }  // 32-byte aligned
  static Reg LoadU(const float* p) { return _mm256_loadu_ps(p); }
  static Reg LoadMasked(Mask m, const float* p) { return _mm256_maskload_ps(p, m); }
  static void Store(float* p, Reg v) { _mm256_store_ps(p, v); }
  static void StoreU(float* p, Reg v) { _mm256_storeu_ps(p, v); }
  static void StoreMasked(float* p, Mask m, Reg v) { _mm256_maskstore_ps(p, m, v); }
  static Reg Keep(Mask m, Reg v) { return _mm256_and_ps(_mm256_castsi256_ps(m), v); }
  static Reg Add(Reg a, Reg b) { return _mm256_add_ps(a, b); }
  static Reg Sub(Reg a, Reg b) { return _mm256_sub_ps(a, b); }
  static Reg Mul(Reg a, Reg b) { return _mm256_mul_ps(a, b); }
  // a / b as a times the reciprocal refined by one Newton step (~23 bits, within 2 ulp of the
  // division): vdivps holds its pipe for several cycles per vector, and GELU divides once or twice
  // per value. b near FLT_MAX gives 0 (rcpps makes no denormals), gelu's limit; NaN stays NaN.
  static Reg Div(Reg a, Reg b) {
    const Reg x0 = _mm256_rcp_ps(b);
    const Reg x1 = _mm256_fmadd_ps(x0, _mm256_fnmadd_ps(b, x0, _mm256_set1_ps(1.0f)), x0);
    return _mm256_mul_ps(a, x1);
  }
  static Reg Fmadd(Reg a, Reg b, Reg c) { return _mm256_fmadd_ps(a, b, c); }
  static Reg Fnmadd(Reg a, Reg b, Reg c) { return _mm256_fnmadd_ps(a, b, c); }
  static float ReduceAdd(Reg v) {  // a fixed tree: (lo + hi) halves, then pairs
    __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    s = _mm_add_ss(s, _mm_movehdup_ps(s));
    return _mm_cvtss_f32(s);
  }
  static Reg RoundNearest(Reg v) {
    return _mm256_round_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  }
  // exp(y) for y in [-87, 88] keeps 2^m a normal float (m in [-126, 127]); beyond, exp's limits
  // (0 or ~1.7e38) change nothing the callers compute. NaN stays NaN (min / max return their
  // second operand when either is NaN).
  static Reg ClampExpArg(Reg y) {
    return _mm256_max_ps(_mm256_set1_ps(-87.0f), _mm256_min_ps(_mm256_set1_ps(88.0f), y));
  }
  static Reg Scale2(Reg v, Reg m) {  // v 2^m, m integral in [-126, 127]
    const __m256i e =
        _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(m), _mm256_set1_epi32(127)), 23);
    return _mm256_mul_ps(v, _mm256_castsi256_ps(e));
  }
  // v rounded to bfloat16 (kept as a float, the low 16 bits 0) with FloatToBf16's bits
  // (gemm_bf16.h): round to nearest even in integer arithmetic, NaN made quiet.
  static Reg RoundBf16(Reg v) {
    const __m256i u = _mm256_castps_si256(v);
    const __m256i high = _mm256_set1_epi32(static_cast<int>(0xFFFF0000u));
    const __m256i lsb = _mm256_and_si256(_mm256_srli_epi32(u, 16), _mm256_set1_epi32(1));
    const __m256i r = _mm256_and_si256(
        _mm256_add_epi32(u, _mm256_add_epi32(lsb, _mm256_set1_epi32(0x7FFF))), high);
    const __m256i quiet = _mm256_or_si256(_mm256_and_si256(u, high), _mm256_set1_epi32(0x00400000));
    const __m256i nan = _mm256_castps_si256(_mm256_cmp_ps(v, v, _CMP_UNORD_Q));
    return _mm256_castsi256_ps(_mm256_blendv_epi8(r, quiet, nan));
  }
  // The first `count` lanes of a RoundBf16 result as bf16 bits at p (their high halves); a
  // ragged end goes through a copy, so nothing past p + count is touched.
  static void StoreBf16(std::uint16_t* p, int count, Reg v) {
    const __m256i h = _mm256_srli_epi32(_mm256_castps_si256(v), 16);
    const __m128i packed =
        _mm_packus_epi32(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
    if (count >= kLanes) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(p), packed);
      return;
    }
    alignas(16) std::uint16_t lanes[kLanes];
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes), packed);
    for (int i = 0; i < count; ++i) p[i] = lanes[i];
  }
};

}  // namespace dfc::nn::simd
