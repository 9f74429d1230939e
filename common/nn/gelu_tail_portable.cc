// The element-wise passes of gelu_tail.h on the portable kernel set: gelu_tail_simd.h on
// simd::Portable. Compiled with the build's own flags: runs on any CPU the binary does.
#include "common/nn/gelu_tail_simd.h"
#include "common/nn/simd_portable.h"

namespace dfc::nn::gelu_tail_internal {

const TailKernels& PortableTail() {
  using V = simd::Portable;
  static const TailKernels kKernels{
      .rows = &simd_tail::Rows<V>,
      .layer_rows = &simd_tail::LayerRows<V>,
      .layer_back_rows = &simd_tail::LayerBackRows<V>,
      .strassen_rows = &simd_tail::StrassenRows<V>,
      .strassen_pays = true,
  };
  return kKernels;
}

}  // namespace dfc::nn::gelu_tail_internal
