// Sgemm's AVX2 + FMA3 kernel set: gemm_simd.h's kernels on simd::Avx2. Compiled with -mavx2 -mfma
// (common/CMakeLists.txt) in every build; gemm.cc calls into it only when the active set (isa.h)
// is avx2, which needs a CPU that has it.
//
// The 6x16 tile (BLIS's Haswell shape): 12 ymm accumulators (6 rows x 2 vectors), 2 for the B row
// and A broadcast from memory into the FMAs, 15 of the 16 registers. Each k step is 2 vector loads
// and 6 broadcasts for 12 FMAs (Zen 3 and Intel since Haswell issue 2 FMAs and 2-3 loads per
// cycle), and 12 chains cover the 4-5 cycle FMA latency on two pipes. Packing is the driver's
// (memcpy of whole row segments).
#include "common/nn/gemm_kernels.h"
#include "common/nn/gemm_simd.h"
#include "common/nn/simd_avx2.h"

namespace dfc::nn::gemm_internal {
namespace avx2 {
namespace {

constexpr int kMr = 6;
constexpr int kNr = 16;
using V = simd::Avx2;

const KernelSet& Kernels() {
  using namespace simd_kernels;
  static constexpr KernelSet kSet{
      .name = "avx2 6x16",
      .mr = kMr,
      .nr = kNr,
      .micro = &Micro<V, kMr, 2>,
      .small_m = &SmallM<V>,
      .pack_a_rows = nullptr,
      .pack_b_cols = nullptr,
      .small_n_dot = &SmallNDot<V>,
      .small_n_outer = &SmallNOuter<V>,
      .micro_direct = &MicroDirect<V, kMr, 2>,
      // BLIS's Haswell blocking for sgemm: KC 256 keeps the 16 KiB B micro-panel in a 32 KiB L1
      // beside the A tiles, MC 168 a 168 KiB A block in a 256-512 KiB L2. 12 tiles = 72 rows per
      // fused block: 144 KiB per 512-wide activation, input and output beside each other in a
      // Zen 3's 512 KiB L2.
      .kc = 256,
      .mc = 168,
      .nc = 2048,
      .fused_panels = 12,
  };
  return kSet;
}

}  // namespace
}  // namespace avx2

const KernelSet& Avx2Kernels() { return avx2::Kernels(); }

}  // namespace dfc::nn::gemm_internal
