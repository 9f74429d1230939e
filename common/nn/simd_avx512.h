// simd::Avx512: the vector type the nn core's SIMD templates (gemm_simd.h, gelu_tail_simd.h) are
// instantiated with in the AVX-512 files. Include it only from files compiled with AVX-512 flags
// (common/CMakeLists.txt); its functions are members of a type of its own, so their instantiations
// never meet another ISA's under one symbol. Stateless.
#pragma once

#include <immintrin.h>

#include <cstdint>

namespace dfc::nn::simd {

struct Avx512 {
  using Reg = __m512;
  using Mask = __mmask16;
  static constexpr int kLanes = 16;
  static constexpr int kRegisters = 32;

  static Mask First(int count) {  // lanes [0, count), count clamped to [0, 16]
    if (count >= 16) return 0xFFFF;
    if (count <= 0) return 0;
    return static_cast<Mask>((1u << count) - 1);
  }
  static Reg Zero() { return _mm512_setzero_ps(); }
  static Reg Set1(float x) { return _mm512_set1_ps(x); }
  static Reg Load(const float* p) { return _mm512_load_ps(p); }  // 64-byte aligned
  static Reg LoadU(const float* p) { return _mm512_loadu_ps(p); }
  static Reg LoadMasked(Mask m, const float* p) { return _mm512_maskz_loadu_ps(m, p); }
  static void Store(float* p, Reg v) { _mm512_store_ps(p, v); }
  static void StoreU(float* p, Reg v) { _mm512_storeu_ps(p, v); }
  static void StoreMasked(float* p, Mask m, Reg v) { _mm512_mask_storeu_ps(p, m, v); }
  static Reg Keep(Mask m, Reg v) { return _mm512_maskz_mov_ps(m, v); }  // lanes off m: 0
  static Reg Add(Reg a, Reg b) { return _mm512_add_ps(a, b); }
  static Reg Sub(Reg a, Reg b) { return _mm512_sub_ps(a, b); }
  static Reg Mul(Reg a, Reg b) { return _mm512_mul_ps(a, b); }
  static Reg Div(Reg a, Reg b) { return _mm512_div_ps(a, b); }
  static Reg Fmadd(Reg a, Reg b, Reg c) { return _mm512_fmadd_ps(a, b, c); }    // a b + c
  static Reg Fnmadd(Reg a, Reg b, Reg c) { return _mm512_fnmadd_ps(a, b, c); }  // c - a b
  static float ReduceAdd(Reg v) { return _mm512_reduce_add_ps(v); }
  static Reg RoundNearest(Reg v) {
    return _mm512_roundscale_ps(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  }
  // exp's argument range: none needed, Scale2 saturates (+inf / 0).
  static Reg ClampExpArg(Reg y) { return y; }
  static Reg Scale2(Reg v, Reg m) { return _mm512_scalef_ps(v, m); }  // v 2^m, m integral
  // v rounded to bfloat16 (kept as a float, the low 16 bits 0) with FloatToBf16's bits
  // (gemm_bf16.h): round to nearest even in integer arithmetic, NaN made quiet.
  static Reg RoundBf16(Reg v) {
    const __m512i u = _mm512_castps_si512(v);
    const __m512i high = _mm512_set1_epi32(static_cast<int>(0xFFFF0000u));
    const __m512i lsb = _mm512_and_si512(_mm512_srli_epi32(u, 16), _mm512_set1_epi32(1));
    const __m512i r = _mm512_and_si512(
        _mm512_add_epi32(u, _mm512_add_epi32(lsb, _mm512_set1_epi32(0x7FFF))), high);
    const __m512i quiet = _mm512_or_si512(_mm512_and_si512(u, high), _mm512_set1_epi32(0x00400000));
    return _mm512_castsi512_ps(
        _mm512_mask_mov_epi32(r, _mm512_cmp_ps_mask(v, v, _CMP_UNORD_Q), quiet));
  }
  // The first `count` lanes of a RoundBf16 result as bf16 bits at p (their high halves).
  static void StoreBf16(std::uint16_t* p, int count, Reg v) {
    _mm512_mask_cvtepi32_storeu_epi16(p, First(count),
                                      _mm512_srli_epi32(_mm512_castps_si512(v), 16));
  }
};

}  // namespace dfc::nn::simd
