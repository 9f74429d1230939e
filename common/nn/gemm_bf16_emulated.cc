// The bf16 GEMM's portable emulation (gemm_bf16_kernels.h): what vdpbf16ps computes, in plain C++,
// so that it runs on any CPU: the tests run the bf16 path through it where the instruction is
// missing. Each bf16 input widened to float exactly (a denormal one read as zero); per pair, the
// odd element's product (exact in float32) added to the float32 accumulator first, then the even
// one's, each sum rounded to nearest even and a denormal sum flushed to zero of its sign: the
// order and flushing measured on Zen 5's vdpbf16ps (gemm_bf16_avx512.cc). It agrees with the
// native kernel bit for bit while no single product falls below FLT_MIN (a denormal product is
// rounded here before its add, exact in the instruction): tests/common/nn/gemm_bf16_test.cc.
#include <cfloat>
#include <cmath>

#include "common/nn/gemm_bf16_kernels.h"

namespace dfc::nn::gemm_internal {
namespace {

constexpr int kMr = 4;

// A bf16 as float, a denormal one as zero of its sign (the instruction's DAZ).
inline float Widen(Bf16 h) {
  return Bf16ToFloat((h & 0x7F80u) == 0 ? static_cast<Bf16>(h & 0x8000u) : h);
}
// A denormal sum as zero of its sign (the instruction's FTZ).
inline float Flush(float x) { return std::fabs(x) < FLT_MIN ? std::copysign(0.0f, x) : x; }

void Micro(int kp, const Bf16* a, long lda, const Bf16* b, int rows, int cols, float beta,
           const float* bias, float* c, int ldc) {
  for (int r = 0; r < rows; ++r) {
    float acc[kBf16Nr] = {};
    const Bf16* ar = a + r * lda;
    for (int p = 0; p < kp; ++p) {
      const float a0 = Widen(ar[2 * p]), a1 = Widen(ar[2 * p + 1]);
      const Bf16* bp = b + static_cast<long>(p) * 2 * kBf16Nr;
      for (int j = 0; j < kBf16Nr; ++j) {
        acc[j] = Flush(acc[j] + a1 * Widen(bp[2 * j + 1]));
        acc[j] = Flush(acc[j] + a0 * Widen(bp[2 * j]));
      }
    }
    float* cr = c + static_cast<long>(r) * ldc;
    for (int j = 0; j < cols; ++j) {
      float v = acc[j];
      if (beta != 0.0f) v += beta * cr[j];
      if (bias != nullptr) v += bias[j];
      cr[j] = v;
    }
  }
}

void Convert(const float* x, std::size_t n, Bf16* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = FloatToBf16(x[i]);
}

}  // namespace

const Bf16KernelSet& EmulatedBf16Kernels() {
  static constexpr Bf16KernelSet kSet{
      .name = "emulated 4x32", .mr = kMr, .micro = &Micro, .convert = &Convert};
  return kSet;
}

}  // namespace dfc::nn::gemm_internal
