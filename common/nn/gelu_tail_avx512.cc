// The element-wise passes of gelu_tail.h on the avx512 kernel set: gelu_tail_simd.h on
// simd::Avx512. Compiled with -mavx512f/dq/bw/vl -mfma in every build (common/CMakeLists.txt);
// handed out only when the active set is avx512.
#include "common/nn/gelu_tail_simd.h"
#include "common/nn/simd_avx512.h"

namespace dfc::nn::gelu_tail_internal {

const TailKernels& Avx512Tail() {
  using V = simd::Avx512;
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
