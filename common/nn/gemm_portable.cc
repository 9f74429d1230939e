// Sgemm's portable kernel set: gemm_simd.h's kernels on simd::Portable (four-float vectors of the
// GCC / Clang vector extensions), compiled with the build's own flags, so it runs on any CPU the
// binary does: SSE2 on x86-64's baseline, NEON on ARM.
//
// The 6x8 tile: 12 four-lane accumulators, 2 for the B row and one broadcast, in 16 registers
// (SSE2; AArch64 has 32). Without FMA each step is a multiply and an add, so 12 chains keep both
// the multiplier and the adder busy. Packing is the driver's.
#include "common/nn/gemm_kernels.h"
#include "common/nn/gemm_simd.h"
#include "common/nn/simd_portable.h"

namespace dfc::nn::gemm_internal {
namespace portable {
namespace {

constexpr int kMr = 6;
constexpr int kNr = 8;
using V = simd::Portable;

const KernelSet& Kernels() {
  using namespace simd_kernels;
  static const KernelSet kSet{
      .name = "portable 6x8",
      .mr = kMr,
      .nr = kNr,
      .micro = &Micro<V, kMr, 2>,
      .small_m = &SmallM<V>,
      .pack_a_rows = nullptr,
      .pack_b_cols = nullptr,
      .small_n_dot = &SmallNDot<V>,
      .small_n_outer = &SmallNOuter<V>,
      .micro_direct = &MicroDirect<V, kMr, 2>,
      .kc = 256,
      .mc = 168,
      .nc = 2048,
      .fused_panels = 12,
  };
  return kSet;
}

}  // namespace
}  // namespace portable

const KernelSet& PortableKernels() { return portable::Kernels(); }

}  // namespace dfc::nn::gemm_internal
