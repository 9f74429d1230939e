// The element-wise passes of gelu_tail.h on the portable kernel set: gelu_tail_simd.h on
// simd::Portable. Compiled with the build's own flags: runs on any CPU the binary does. The
// Strassen ODE pays: 7.93 against 8.62 s for the 13,056-row return ODE on one thread of a Zen 5
// (nn_bench BM_ReturnOde).
#include "common/nn/gelu_tail_simd.h"
#include "common/nn/simd_portable.h"

namespace dfc::nn::gelu_tail_internal {

const TailKernels& PortableTail() {
  return simd_tail::KernelsOf<simd::Portable, /*kStrassenPays=*/true>();
}

}  // namespace dfc::nn::gelu_tail_internal
