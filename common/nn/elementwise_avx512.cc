// elementwise.h's kernels for the avx512 kernel set (elementwise_simd.h on simd::Avx512).
#include "common/nn/elementwise_simd.h"
#include "common/nn/simd_avx512.h"

namespace dfc::nn::elementwise_internal {

const ElementwiseKernels& Avx512Elementwise() { return simd_elementwise::Kernels<simd::Avx512>(); }

}  // namespace dfc::nn::elementwise_internal
