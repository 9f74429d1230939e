// simd::Portable: the vector type of the portable instantiations of the nn core's SIMD templates:
// four floats as a GCC / Clang vector extension, which any target lowers to its own vectors (SSE2
// on x86-64's baseline, NEON on ARM, VEX with -march=native). No fused multiply-add is assumed: a
// b + c is two roundings, as the baseline has no FMA. Masked loads and stores go lane by lane, so
// they never touch memory past a row's end. Stateless.
#pragma once

#include <cstdint>
#include <cstring>

namespace dfc::nn::simd {

struct Portable {
  typedef float Reg __attribute__((vector_size(16)));
  typedef int Mask __attribute__((vector_size(16)));
  static constexpr int kLanes = 4;
  static constexpr int kRegisters = 16;

  static Mask First(int count) { return Mask{0, 1, 2, 3} < count; }
  static Reg Zero() { return Reg{0, 0, 0, 0}; }
  static Reg Set1(float x) { return Reg{x, x, x, x}; }
  static Reg Load(const float* p) { return *reinterpret_cast<const Reg*>(p); }  // 16-byte aligned
  static Reg LoadU(const float* p) {
    Reg v;
    std::memcpy(&v, p, sizeof(v));
    return v;
  }
  static Reg LoadMasked(Mask m, const float* p) {
    Reg v = Zero();
    for (int i = 0; i < kLanes; ++i) {
      if (m[i]) v[i] = p[i];
    }
    return v;
  }
  static void Store(float* p, Reg v) { *reinterpret_cast<Reg*>(p) = v; }
  static void StoreU(float* p, Reg v) { std::memcpy(p, &v, sizeof(v)); }
  static void StoreMasked(float* p, Mask m, Reg v) {
    for (int i = 0; i < kLanes; ++i) {
      if (m[i]) p[i] = v[i];
    }
  }
  static Reg Keep(Mask m, Reg v) { return m ? v : Zero(); }
  static Reg Add(Reg a, Reg b) { return a + b; }
  static Reg Sub(Reg a, Reg b) { return a - b; }
  static Reg Mul(Reg a, Reg b) { return a * b; }
  static Reg Div(Reg a, Reg b) { return a / b; }
  static Reg Fmadd(Reg a, Reg b, Reg c) { return a * b + c; }
  static Reg Fnmadd(Reg a, Reg b, Reg c) { return c - a * b; }
  static float ReduceAdd(Reg v) { return (v[0] + v[2]) + (v[1] + v[3]); }
  static Reg RoundNearest(Reg v) {  // |v| < 2^22 (ClampExpArg's range): 1.5 2^23 rounds to even
    const Reg magic = Set1(12582912.0f);
    return (v + magic) - magic;
  }
  static Reg ClampExpArg(Reg y) {  // as Avx2's; NaN stays NaN
    y = y > 88.0f ? Set1(88.0f) : y;
    return y < -87.0f ? Set1(-87.0f) : y;
  }
  static Reg Scale2(Reg v, Reg m) {  // v 2^m, m integral in [-126, 127]
    typedef int Int __attribute__((vector_size(16)));
    const Int e = (__builtin_convertvector(m, Int) + 127) << 23;
    Reg scale;
    std::memcpy(&scale, &e, sizeof(scale));
    return v * scale;
  }
  // v rounded to bfloat16 (kept as a float, the low 16 bits 0) with FloatToBf16's bits
  // (gemm_bf16.h): round to nearest even in integer arithmetic, NaN made quiet.
  static Reg RoundBf16(Reg v) {
    typedef std::uint32_t Bits __attribute__((vector_size(16)));
    Bits u;
    std::memcpy(&u, &v, sizeof(u));
    const Bits rounded = (u + 0x7FFFu + ((u >> 16) & 1u)) & 0xFFFF0000u;
    const Bits quiet = (u & 0xFFFF0000u) | 0x00400000u;
    const Bits out = (u & 0x7FFFFFFFu) > 0x7F800000u ? quiet : rounded;
    Reg r;
    std::memcpy(&r, &out, sizeof(r));
    return r;
  }
  // The first `count` lanes of a RoundBf16 result as bf16 bits at p (their high halves).
  static void StoreBf16(std::uint16_t* p, int count, Reg v) {
    for (int i = 0; i < kLanes && i < count; ++i) {
      std::uint32_t u;
      const float x = v[i];
      std::memcpy(&u, &x, 4);
      p[i] = static_cast<std::uint16_t>(u >> 16);
    }
  }
};

}  // namespace dfc::nn::simd
