// elementwise.h's kernels for the portable kernel set (elementwise_simd.h on simd::Portable).
#include "common/nn/elementwise_simd.h"
#include "common/nn/simd_portable.h"

namespace dfc::nn::elementwise_internal {

const ElementwiseKernels& PortableElementwise() {
  return simd_elementwise::Kernels<simd::Portable>();
}

}  // namespace dfc::nn::elementwise_internal
