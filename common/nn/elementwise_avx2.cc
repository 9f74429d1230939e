// elementwise.h's kernels for the avx2 kernel set (elementwise_simd.h on simd::Avx2).
#include "common/nn/elementwise_simd.h"
#include "common/nn/simd_avx2.h"

namespace dfc::nn::elementwise_internal {

const ElementwiseKernels& Avx2Elementwise() { return simd_elementwise::Kernels<simd::Avx2>(); }

}  // namespace dfc::nn::elementwise_internal
