// elementwise.h's dispatch to the active kernel set (isa.h).
#include "common/nn/elementwise.h"

#include "common/nn/isa.h"

namespace dfc::nn {
namespace {

const elementwise_internal::ElementwiseKernels& Active() {
#if DFC_X86_KERNELS
  switch (Fp32Isa(ActiveIsa())) {
    case KernelIsa::kAvx512Bf16:  // Fp32Isa maps it to avx512
    case KernelIsa::kAvx512:
      return elementwise_internal::Avx512Elementwise();
    case KernelIsa::kAvx2:
      return elementwise_internal::Avx2Elementwise();
    case KernelIsa::kPortable:
      break;
  }
#endif
  return elementwise_internal::PortableElementwise();
}

}  // namespace

void AdamUpdate(long begin, long end, float* p, const float* g, float* m, float* v,
                const AdamScalars& s) {
  Active().adam_update(begin, end, p, g, m, v, s);
}

bool AdamUpdateSaving(long begin, long end, float* p, const float* g, float* m, float* v,
                      const AdamScalars& s, const AdamSaved& saved) {
  return Active().adam_update_saving(begin, end, p, g, m, v, s, saved);
}

float QuantileHuberRow(const float* t, int m, float zi, float tau, float kappa, float* dz) {
  return Active().quantile_huber_row(t, m, zi, tau, kappa, dz);
}

}  // namespace dfc::nn
