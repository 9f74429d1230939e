// The element-wise passes of gelu_tail.h on the avx512 kernel set: gelu_tail_simd.h on
// simd::Avx512. Compiled with -mavx512f/dq/bw/vl -mfma in every build (common/CMakeLists.txt);
// handed out only when the active set is avx512. The Strassen ODE pays: 8.6 % on the 13,056-row
// return ODE at width 512 (strassen.h).
#include "common/nn/gelu_tail_simd.h"
#include "common/nn/simd_avx512.h"

namespace dfc::nn::gelu_tail_internal {

const TailKernels& Avx512Tail() {
  return simd_tail::KernelsOf<simd::Avx512, /*kStrassenPays=*/true>();
}

}  // namespace dfc::nn::gelu_tail_internal
