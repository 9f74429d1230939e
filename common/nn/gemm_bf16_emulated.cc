// The bf16 GEMM's portable emulation (gemm_bf16_kernels.h): each bf16 input widened to float
// exactly, each pair's two products (exact in float32) added to the float32 accumulator one after
// the other, even element first. What vdpbf16ps computes up to the order of the pair's two
// additions and its flushing of denormals (tests/common/nn/gemm_bf16_test.cc states the
// agreement). Plain C++, so it runs on any CPU: the tests run the bf16 path through it where the
// instruction is missing.
#include "common/nn/gemm_bf16_kernels.h"

namespace dfc::nn::gemm_internal {
namespace {

constexpr int kMr = 4;

void Micro(int kp, const Bf16* a, long lda, const Bf16* b, int rows, int cols, float beta,
           const float* bias, float* c, int ldc) {
  for (int r = 0; r < rows; ++r) {
    float acc[kBf16Nr] = {};
    const Bf16* ar = a + r * lda;
    for (int p = 0; p < kp; ++p) {
      const float a0 = Bf16ToFloat(ar[2 * p]), a1 = Bf16ToFloat(ar[2 * p + 1]);
      const Bf16* bp = b + static_cast<long>(p) * 2 * kBf16Nr;
      for (int j = 0; j < kBf16Nr; ++j) {
        acc[j] += a0 * Bf16ToFloat(bp[2 * j]);
        acc[j] += a1 * Bf16ToFloat(bp[2 * j + 1]);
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
