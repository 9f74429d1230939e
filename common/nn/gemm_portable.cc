// Sgemm's portable kernel set: gemm_simd.h's kernels on simd::Portable (four-float vectors of the
// GCC / Clang vector extensions), compiled with the build's own flags, so it runs on any CPU the
// binary does: SSE2 on x86-64's baseline, NEON on ARM.
//
// The 5x8 tile: 10 four-lane accumulators, 2 for the B row and temporaries for the products, in
// SSE2's 16 registers (a 6x8 tile with A copies spilled an accumulator: 24-26 GFLOP/s against
// 36-38 for 5x8 on Zen 5; 6x8 broadcasting A, 34-37; 4x12 and 8x8 slower; Eigen's SSE2 GEMM in
// the same runs ~41). Without FMA each step is a multiply and an add. Packing is the driver's, with
// each A value stored four times (a_copies): SSE2 has no broadcast load, and a broadcast is a load
// and a shuffle; with the copies the packed kernel's A operands are plain aligned loads (the direct
// kernel, reading A in place, still broadcasts).
#include "common/nn/gemm_kernels.h"
#include "common/nn/gemm_simd.h"
#include "common/nn/simd_portable.h"

namespace dfc::nn::gemm_internal {
namespace portable {
namespace {

constexpr int kMr = 5;
constexpr int kNr = 8;
using V = simd::Portable;

const KernelSet& Kernels() {
  using namespace simd_kernels;
  static constexpr KernelSet kSet{
      .name = "portable 5x8",
      .mr = kMr,
      .nr = kNr,
      .micro = &Micro<V, kMr, 2, V::kLanes>,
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
      .a_copies = V::kLanes,
  };
  return kSet;
}

}  // namespace
}  // namespace portable

const KernelSet& PortableKernels() { return portable::Kernels(); }

}  // namespace dfc::nn::gemm_internal
