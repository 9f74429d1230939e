// The element-wise passes of gelu_tail.h on the avx2 kernel set: gelu_tail_simd.h on simd::Avx2.
// Compiled with -mavx2 -mfma in every build (common/CMakeLists.txt); handed out only when the
// active set is avx2.
// The Strassen ODE pays, barely: 2,248 against 2,291 ms for the 13,056-row return ODE on one
// thread of a Zen 5 (nn_bench BM_ReturnOde).
#include "common/nn/gelu_tail_simd.h"
#include "common/nn/simd_avx2.h"

namespace dfc::nn::gelu_tail_internal {

const TailKernels& Avx2Tail() { return simd_tail::KernelsOf<simd::Avx2, /*kStrassenPays=*/true>(); }

}  // namespace dfc::nn::gelu_tail_internal
