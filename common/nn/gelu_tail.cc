// The element-wise passes' dispatch to the active kernel set (gelu_tail.h, isa.h).
#include "common/nn/gelu_tail.h"

#include "common/check.h"

namespace dfc::nn {
namespace gelu_tail_internal {

const TailKernels& TailKernelsFor(KernelIsa isa) {
#if DFC_X86_KERNELS
  switch (Fp32Isa(isa)) {
    case KernelIsa::kAvx512Bf16:  // Fp32Isa maps it to avx512
    case KernelIsa::kAvx512:
      return Avx512Tail();
    case KernelIsa::kAvx2:
      return Avx2Tail();
    case KernelIsa::kPortable:
      break;
  }
#else
  (void)isa;  // CpuHasIsa never allows another set here
#endif
  return PortableTail();
}

}  // namespace gelu_tail_internal

namespace {
const gelu_tail_internal::TailKernels& Active() {
  return gelu_tail_internal::TailKernelsFor(ActiveIsa());
}
}  // namespace

void GeluLayerNormBackwardRows(int n, int width, float* g, const GeluLayerNormGrad& in) {
  Active().layer_back_rows(n, width, g, in);
}

void GeluLayerNormRows(int n, int width, const float* z, const GeluLayerNormOut& out) {
  Active().layer_rows(n, width, z, out);
}

bool StrassenTailAvailable() { return Active().strassen_pays; }

void StrassenTailRows(int n, int width, const StrassenTailIn& in, const StrassenTailOut& out) {
  DFC_CHECK(width % 32 == 0) << "StrassenTailRows of width " << width << " (needs halves of 16k)";
  Active().strassen_rows(n, width, in, out);
}

void GeluTailRows(int n, int width, const GeluTailIn& in, const GeluTailOut& out) {
  Active().rows(n, width, in, out);
}

}  // namespace dfc::nn
